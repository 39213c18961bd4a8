// The percentile definition against numpy.percentile's documented default (method "linear"):
// values worked out by hand from its formula and numpy's own documentation example.
#include "pendant/metrics/percentile.hpp"

#include <gtest/gtest.h>

#include <cmath>

using pendant::metrics::percentile;

TEST(Percentile, LinearBetweenClosestRanksAsNumpy) {
  // numpy docs: a = [[10, 7, 4], [3, 2, 1]]; np.percentile(a, 50) == 3.5
  EXPECT_DOUBLE_EQ(percentile({10, 7, 4, 3, 2, 1}, 50), 3.5);
  // [1, 2, 3, 4]: rank = p/100 * 3
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);  // rank 1.5
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 90), 3.7);  // rank 2.7
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 100), 4.0);
  // [15, 20, 35, 40, 50], p40: rank 1.6 -> 20 + 0.6 * 15 = 29
  EXPECT_DOUBLE_EQ(percentile({15, 20, 35, 40, 50}, 40), 29.0);
  EXPECT_DOUBLE_EQ(percentile({7}, 99), 7.0);
}

TEST(Percentile, EmptyIsNaN) {
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}
