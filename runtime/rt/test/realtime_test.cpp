#include "pendant/rt/realtime.hpp"

#include <gtest/gtest.h>

namespace pendant::rt {
namespace {

TEST(Realtime, LoadsAndValidatesConfig) {
  const auto root = config::ConfigNode::parse(
      "realtime:\n  lock_memory: true\n  fifo_priority: 80\n  cpu_affinity: [1]\n", "svc.yaml");
  const auto cfg = load_realtime_config(root.child("realtime"));
  EXPECT_TRUE(cfg.lock_memory);
  EXPECT_EQ(cfg.fifo_priority, 80);
  EXPECT_EQ(cfg.cpu_affinity, std::vector<int>{1});
  const auto bad = config::ConfigNode::parse("realtime:\n  fifo_priority: 120\n", "svc.yaml");
  try {
    load_realtime_config(bad.child("realtime"));
    FAIL() << "priority 120 accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("svc.yaml: realtime.fifo_priority: 120"),
              std::string::npos);
  }
}

TEST(Realtime, DefaultsApplyNothingAndNeverFail) {
  const auto report = apply_realtime(RealtimeConfig{});
  EXPECT_TRUE(report.applied.empty());
  EXPECT_TRUE(report.failures.empty());
}

TEST(Realtime, AffinityToCpuZeroIsApplied) {
  RealtimeConfig cfg;
  cfg.cpu_affinity = {0};
  const auto report = apply_realtime(cfg);
  ASSERT_EQ(report.applied.size(), 1u) << (report.failures.empty() ? "" : report.failures[0]);
  EXPECT_EQ(report.applied[0], "affinity 0");
}

}  // namespace
}  // namespace pendant::rt
