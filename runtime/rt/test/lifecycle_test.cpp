#include "pendant/rt/lifecycle.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace pendant::rt {
namespace {

class RecordingNode : public LifecycleNode {
 public:
  bool fail_configure = false;
  bool refuse_activate = false;
  std::vector<std::string> calls;

 protected:
  void on_configure() override {
    calls.emplace_back("configure");
    if (fail_configure) throw std::runtime_error("bad.yaml: x: -1: must be > 0");
  }
  bool on_activate(std::string& error) override {
    calls.emplace_back("activate");
    if (refuse_activate) error = "not armed";
    return !refuse_activate;
  }
  void on_deactivate() override { calls.emplace_back("deactivate"); }
  void on_shutdown() override { calls.emplace_back("shutdown"); }
};

TEST(Lifecycle, FollowsTheStateMachine) {
  RecordingNode n;
  EXPECT_EQ(n.state(), LifecycleState::kUnconfigured);
  EXPECT_FALSE(n.activate()) << "activate from unconfigured must be refused";
  n.configure();
  EXPECT_EQ(n.state(), LifecycleState::kInactive);
  EXPECT_TRUE(n.activate());
  EXPECT_EQ(n.state(), LifecycleState::kActive);
  EXPECT_FALSE(n.cleanup()) << "cleanup only from inactive";
  EXPECT_TRUE(n.deactivate());
  EXPECT_TRUE(n.cleanup());
  EXPECT_EQ(n.state(), LifecycleState::kUnconfigured);
}

TEST(Lifecycle, ConfigureErrorPropagatesAndKeepsState) {
  RecordingNode n;
  n.fail_configure = true;
  EXPECT_THROW(n.configure(), std::runtime_error);
  EXPECT_EQ(n.state(), LifecycleState::kUnconfigured);
}

TEST(Lifecycle, RefusedActivationStaysInactiveWithReason) {
  RecordingNode n;
  n.refuse_activate = true;
  n.configure();
  EXPECT_FALSE(n.activate());
  EXPECT_EQ(n.state(), LifecycleState::kInactive);
  EXPECT_EQ(n.last_error(), "activate failed: not armed");
}

TEST(Lifecycle, ShutdownDeactivatesFirst) {
  RecordingNode n;
  n.configure();
  n.activate();
  n.shutdown();
  EXPECT_EQ(n.state(), LifecycleState::kFinalized);
  EXPECT_EQ(n.calls, (std::vector<std::string>{"configure", "activate", "deactivate", "shutdown"}));
}

}  // namespace
}  // namespace pendant::rt
