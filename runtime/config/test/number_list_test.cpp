// parse_number_list: what it accepts, and that every refusal names the option, the text and the
// bad item.
#include "pendant/config/number_list.hpp"

#include <gtest/gtest.h>

#include <string>

using pendant::config::ConfigError;
using pendant::config::parse_number_list;

namespace {
std::string refusal(const std::string& text, std::size_t expected) {
  try {
    parse_number_list(text, "--initial", expected);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}
}  // namespace

TEST(NumberList, ParsesFiniteNumbers) {
  EXPECT_EQ(parse_number_list("0.15,0.2, 0.2 ,0,-1e-3", "--initial", 5),
            (std::vector<double>{0.15, 0.2, 0.2, 0.0, -1e-3}));
  EXPECT_EQ(parse_number_list("7", "x"), std::vector<double>{7.0});
}

TEST(NumberList, RefusesWithOptionTextAndItem) {
  EXPECT_EQ(refusal("0.1,abc,0", 0), "--initial: '0.1,abc,0': 'abc' is not a finite number");
  EXPECT_EQ(refusal("0.1,2x", 0), "--initial: '0.1,2x': '2x' is not a finite number");
  EXPECT_EQ(refusal("0.1,,0", 0), "--initial: '0.1,,0': '' is not a finite number");
  EXPECT_EQ(refusal("", 0), "--initial: '': '' is not a finite number");
  EXPECT_EQ(refusal("1,nan", 0), "--initial: '1,nan': 'nan' is not a finite number");
  EXPECT_EQ(refusal("1,inf", 0), "--initial: '1,inf': 'inf' is not a finite number");
  EXPECT_EQ(refusal("1,1e999", 0), "--initial: '1,1e999': '1e999' is not a finite number");
  EXPECT_EQ(refusal("1,2,3", 5), "--initial: '1,2,3': needs 5 comma-separated numbers, got 3");
  EXPECT_EQ(refusal("1,2,3,4,5,6", 5),
            "--initial: '1,2,3,4,5,6': needs 5 comma-separated numbers, got 6");
}
