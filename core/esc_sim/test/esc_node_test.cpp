// ESC node against analytic facts: the first-order step response T(t) = T_ss (1 - exp(-t/tau)),
// exponential decay after the watchdog fires, thrust = 9 N (cmd/8191)^2 at steady state, the
// configured Status/NodeStatus rates, and the DroneCAN encoding of what it sends.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pendant/dronecan/codec.hpp"
#include "pendant/esc_sim/esc_node.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace dc = pendant::dronecan;
namespace es = pendant::esc_sim;

namespace {

constexpr std::uint64_t kMs = 1'000'000;

struct VectorSink final : es::FrameSink {
  std::vector<dc::CanFrame> frames;
  void send(const dc::CanFrame& f) noexcept override { frames.push_back(f); }
};

struct NullSink final : es::FrameSink {
  std::size_t count = 0;
  void send(const dc::CanFrame&) noexcept override { ++count; }
};

void command(es::EscNode& node, std::vector<int> values, std::uint64_t t_ns, std::uint8_t tid = 0) {
  dc::RawCommand c;
  c.count = static_cast<std::uint8_t>(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) c.cmd[i] = static_cast<std::int16_t>(values[i]);
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(c, {16, 10, tid}, batch));
  for (const auto& f : batch.view()) node.on_frame(f, t_ns);
}

es::EscConfig config(std::uint8_t index) {
  es::EscConfig c;
  c.node_id = static_cast<std::uint8_t>(20 + index);
  c.esc_index = index;
  c.motor.time_constant_s = 0.05;
  c.watchdog_timeout_s = 0.1;
  return c;
}

}  // namespace

TEST(EscNode, FirstOrderStepResponseToFullCommand) {
  es::EscNode node(config(2));
  NullSink sink;
  node.poll(0, sink);
  EXPECT_EQ(node.state(), es::EscState::kIdle);
  EXPECT_EQ(node.thrust_n(), 0.0);
  // Commands every 10 ms keep the watchdog quiet; index 2 is full scale.
  for (std::uint64_t t = 0; t <= 300 * kMs; t += 10 * kMs) {
    command(node, {0, 100, 8191, 100}, t, static_cast<std::uint8_t>(t / (10 * kMs)));
    node.poll(t, sink);
    const double expected = 9.0 * (1.0 - std::exp(-static_cast<double>(t) * 1e-9 / 0.05));
    EXPECT_NEAR(node.thrust_n(), expected, 1e-9) << "t = " << t;
  }
  EXPECT_EQ(node.last_command(), 8191);
  EXPECT_EQ(node.state(), es::EscState::kRunning);
  EXPECT_EQ(node.commands_received(), 31u);
}

TEST(EscNode, SteadyStateThrustIsQuadraticInCommand) {
  for (int cmd : {0, 1000, 4096, 8191, -500}) {
    es::EscNode node(config(0));
    NullSink sink;
    for (std::uint64_t t = 0; t <= 1000 * kMs; t += 20 * kMs) {
      command(node, {cmd}, t, static_cast<std::uint8_t>(t / (20 * kMs)));
      node.poll(t, sink);
    }
    const double c = std::max(cmd, 0) / 8191.0;
    EXPECT_NEAR(node.thrust_n(), 9.0 * c * c, 1e-6) << cmd;  // 20 tau: exp(-20) ~ 2e-9
  }
}

TEST(EscNode, WatchdogFiresAndThrustDecaysToZero) {
  es::EscNode node(config(0));
  NullSink sink;
  for (std::uint64_t t = 0; t <= 500 * kMs; t += 2 * kMs) {  // 500 Hz, 10 tau: at 9 N
    command(node, {8191}, t, static_cast<std::uint8_t>(t / (2 * kMs)));
    node.poll(t, sink);
  }
  const double t_stop_s = 0.5;
  const double thrust_at_stop = node.thrust_n();
  EXPECT_NEAR(thrust_at_stop, 9.0, 1e-3);
  node.poll(590 * kMs, sink);  // 90 ms after the last command: still running
  EXPECT_FALSE(node.watchdog_tripped());
  node.poll(650 * kMs, sink);  // 150 ms: tripped at 600 ms
  EXPECT_TRUE(node.watchdog_tripped());
  EXPECT_EQ(node.watchdog_trips(), 1u);
  // Target stays 9 N until the trip (steady state), then T = 9 exp(-(t - 0.6) / tau).
  for (double t_s : {0.65, 0.7, 0.9}) {
    node.poll(static_cast<std::uint64_t>(std::llround(t_s * 1e9)), sink);
    const double expected = 9.0 * std::exp(-(t_s - (t_stop_s + 0.1)) / 0.05);
    EXPECT_NEAR(node.thrust_n(), expected, 1e-3) << t_s;
  }
  node.poll(2000 * kMs, sink);
  EXPECT_LT(node.thrust_n(), 1e-9);
  // Commands resume: running again.
  command(node, {4096}, 2001 * kMs, 1);
  EXPECT_EQ(node.state(), es::EscState::kRunning);
}

TEST(EscNode, SendsStatusAt50HzAndNodeStatusAt1HzReportingWatchdog) {
  es::EscNode node(config(3));
  VectorSink sink;
  command(node, {0, 0, 0, 8191}, 0);
  for (std::uint64_t t = 0; t < 2000 * kMs; t += 1 * kMs) node.poll(t, sink);  // no more commands
  dc::Decoder dec;
  dc::Transfer tr;
  int status = 0, node_status = 0;
  std::uint32_t last_error_count = 0;
  std::uint8_t last_health = 0;
  for (const auto& f : sink.frames) {
    if (dec.feed(f, 0, tr).outcome != dc::FeedResult::kComplete) continue;
    EXPECT_EQ(tr.source_node, 23);
    if (tr.kind == dc::MessageKind::kEscStatus) {
      ++status;
      EXPECT_EQ(tr.esc_status.esc_index, 3);
      EXPECT_EQ(tr.priority, 24);
      last_error_count = tr.esc_status.error_count;
    } else if (tr.kind == dc::MessageKind::kNodeStatus) {
      ++node_status;
      last_health = tr.node_status.health;
    }
  }
  EXPECT_EQ(status, 100);  // 2 s at 50 Hz
  EXPECT_EQ(node_status, 2);
  EXPECT_EQ(dec.counters().malformed(), 0u);
  EXPECT_EQ(last_error_count, 1u);  // the watchdog trip, reported in Status
  EXPECT_EQ(last_health, dc::NodeStatus::kWarning);
}

TEST(EscNode, IgnoresCommandsWithoutItsIndexAndOtherTypes) {
  es::EscNode node(config(5));
  command(node, {8191, 8191}, 0);
  EXPECT_EQ(node.commands_received(), 0u);
  EXPECT_EQ(node.commands_without_index(), 1u);
  EXPECT_EQ(node.state(), es::EscState::kIdle);
}

TEST(EscNode, HotPathDoesNotAllocate) {
  es::EscNode node(config(1));
  NullSink sink;
  dc::RawCommand c;
  c.count = 8;
  dc::FrameBatch batch;
  pendant::testing::AllocationGuard guard;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    dc::encode(c, {16, 10, static_cast<std::uint8_t>(i)}, batch);
    for (const auto& f : batch.view()) node.on_frame(f, i * 2 * kMs);
    node.poll(i * 2 * kMs, sink);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(node.commands_received(), 1000u);
  EXPECT_GT(sink.count, 0u);
}

TEST(EscNode, BadConfigurationNamesFieldAndValue) {
  es::EscConfig c = config(0);
  c.esc_index = 25;
  try {
    es::EscNode node(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("esc_index: 25"), std::string::npos) << e.what();
  }
  c = config(0);
  c.motor.time_constant_s = -1;
  EXPECT_THROW(es::EscNode{c}, std::invalid_argument);
}
