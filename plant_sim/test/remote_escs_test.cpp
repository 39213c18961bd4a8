// RemoteEscModel against the first-order lag's analytic solution: between reports each rotor goes
// from the reported thrust towards the target with exp(-dt / tau); a silence longer than the
// watchdog spins the rotors down from then on (counted once); a non-finite report is refused.
#include "../remote_escs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using pendant::plant_sim::RemoteEscModel;
constexpr std::uint64_t kMs = 1'000'000;

pendant::msg::EscNodeThrusts report(double thrust, double target) {
  pendant::msg::EscNodeThrusts r{};
  r.count = 4;
  r.time_constant_s = 0.05;
  for (int i = 0; i < 4; ++i) {
    r.thrust[i] = thrust + i;
    r.target[i] = target + i;
    r.commands[i] = 10;
  }
  r.status_sent = 123;
  r.malformed_rx = 4;
  return r;
}

TEST(RemoteEscs, FollowsTheLagBetweenReports) {
  RemoteEscModel m(4, 0.1);
  EXPECT_EQ(m.thrust_n(0, 0), 0.0);  // nothing reported yet
  m.on_report(report(1.0, 5.0), 1000 * kMs);
  EXPECT_DOUBLE_EQ(m.thrust_n(0, 1000 * kMs), 1.0);
  // 50 ms = one time constant: 63.2 % of the way.
  EXPECT_NEAR(m.thrust_n(0, 1050 * kMs), 5.0 - 4.0 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(m.thrust_n(3, 1050 * kMs), 8.0 - 4.0 * std::exp(-1.0), 1e-12);
  EXPECT_EQ(m.commands(), 10u);
  EXPECT_EQ(m.status_sent(), 123u);
  EXPECT_EQ(m.malformed_rx(), 4u);
  EXPECT_EQ(m.silences(), 0u);
}

TEST(RemoteEscs, SilenceSpinsTheRotorsDownOnce) {
  RemoteEscModel m(4, 0.1);
  m.on_report(report(5.0, 5.0), 0);
  EXPECT_DOUBLE_EQ(m.thrust_n(0, 100 * kMs), 5.0);  // at the watchdog: still there
  // 150 ms: 50 ms of spin-down from 100 ms.
  EXPECT_NEAR(m.thrust_n(0, 150 * kMs), 5.0 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(m.thrust_n(0, 200 * kMs), 5.0 * std::exp(-2.0), 1e-12);
  EXPECT_EQ(m.silences(), 1u);
  m.on_report(report(2.0, 2.0), 300 * kMs);  // back
  EXPECT_DOUBLE_EQ(m.thrust_n(0, 350 * kMs), 2.0);
  EXPECT_EQ(m.silences(), 1u);
}

TEST(RemoteEscs, CountsReportIntervalsLongerThanTenPeriods) {
  RemoteEscModel m(4, 0.1);
  m.on_report(report(1.0, 1.0), 0);
  m.on_report(report(1.0, 1.0), 2 * kMs);
  m.on_report(report(1.0, 1.0), 22 * kMs);  // exactly 20 ms: not longer
  EXPECT_EQ(m.long_gaps(), 0u);
  m.on_report(report(1.0, 1.0), 42 * kMs + 1);  // 20 ms + 1 ns
  m.on_report(report(1.0, 1.0), 80 * kMs);
  EXPECT_EQ(m.long_gaps(), 2u);
  EXPECT_EQ(m.max_gap_ns(), 38 * kMs - 1);
}

TEST(RemoteEscs, NonFiniteReportIsRefused) {
  RemoteEscModel m(4, 0.1);
  m.on_report(report(1.0, 1.0), 0);
  auto bad = report(1.0, 1.0);
  bad.target[2] = std::numeric_limits<double>::quiet_NaN();
  m.on_report(bad, 10 * kMs);
  EXPECT_EQ(m.rejected(), 1u);
  EXPECT_EQ(m.reports(), 1u);
  EXPECT_TRUE(std::isfinite(m.thrust_n(2, 20 * kMs)));
}

}  // namespace
