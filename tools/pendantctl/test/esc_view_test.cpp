// pendantctl's ESC table: every ESC of the report on its own line with its values, an ESC that
// stopped reporting and one that never did flagged as such, a silent esc_output said so.
#include "../esc_view.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

pendant::msg::EscTelemetry report() {
  pendant::msg::EscTelemetry t{};
  t.header.timestamp = 10'000'000'000;
  t.count = 3;
  t.status_timeout_ms = 500;
  auto& a = t.esc[0];
  a = {0, 2, 16.0f, 2.5f, 300.0f, 6000, 50, 9'990'000'000, 20, 1234, true};
  auto& b = t.esc[1];
  b = {1, 5, 15.5f, 0.0f, 301.0f, 0, 0, 8'800'000'000, 21, 99, false};
  t.esc[2].index = 2;  // never reported
  return t;
}

TEST(EscView, TablePerEscWithTheReportingFlags) {
  const auto l = lines(pendant::ctl::esc_table(report(), 100'000'000));
  ASSERT_EQ(l.size(), 4u);
  EXPECT_NE(l[0].find("K  errors  status (timeout 500 ms)"), std::string::npos) << l[0];
  EXPECT_EQ(l[1], "       0   20   6000   16.0    2.50  300.0       2  ok");
  EXPECT_EQ(
      l[2],
      "       1   21      0   15.5    0.00  301.0       5  STOPPED REPORTING (last 1.2 s ago)");
  EXPECT_EQ(l[3], "       2    -      -      -       -      -       -  NEVER REPORTED");
}

TEST(EscView, SilentEscOutputAndWatchdogAreSaid) {
  auto t = report();
  t.watchdog_tripped = true;
  const std::string text = pendant::ctl::esc_table(t, 3'000'000'000);
  EXPECT_NE(text.find("command watchdog: TRIPPED"), std::string::npos);
  EXPECT_NE(text.find("esc_output silent for 3.0 s"), std::string::npos);
}

TEST(EscView, JsonCarriesEveryField) {
  const auto j = pendant::ctl::esc_json(report());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["rpm"], 6000);
  EXPECT_EQ(j[0]["node_id"], 20);
  EXPECT_EQ(j[0]["temperature_k"], 300.0);
  EXPECT_EQ(j[0]["error_count"], 2);
  EXPECT_EQ(j[1]["state"], "STOPPED REPORTING");
  EXPECT_EQ(j[2]["state"], "NEVER REPORTED");
  EXPECT_EQ(j[2]["reporting"], false);
}

}  // namespace
