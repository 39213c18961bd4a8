// A RawCommand through the SocketCAN adapter reaches the ESC nodes with the right values, candump
// sees the frames with the expected ids and bytes, and the ESC watchdog (in the pendant_esc_host
// process) fires when the commands stop, visible in Status on the bus and in the host's summary.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bus_fixture.hpp"

namespace ct = pendant::cantest;
namespace dc = pendant::dronecan;
namespace sc = pendant::socketcan;

namespace {

// Runs `cmd` and returns its stdout, while `while_running` executes in another thread until the
// command has exited (e.g. resend a frame until candump caught it).
std::string run_capture(const std::string& cmd,
                        const std::function<void(std::atomic<bool>&)>& while_running) {
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {};
  std::atomic<bool> done{false};
  std::thread side([&] { while_running(done); });
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  done = true;
  side.join();
  return out;
}

}  // namespace

TEST(CanEsc, SpecExampleReachesEscNodesAndCandump) {
  ct::EscBank bank(4, 10, /*send_status=*/false);
  sc::SocketCan tx = sc::SocketCan::open("vcan0");
  dc::RawCommand cmd;
  cmd.count = 4;
  cmd.cmd = {0, 1000, 8191, -8192};
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(cmd, {16, 10, 0}, batch));
  // candump exits after the first frame; keep sending until then (it needs time to start).
  const std::string dump =
      run_capture("timeout 20 candump -L -n 1 vcan0", [&](std::atomic<bool>& done) {
        while (!done) {
          tx.send_transfer(batch.view());
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
  EXPECT_NE(dump.find(" vcan0 1004060A#0003A03FF7C020C0"), std::string::npos) << dump;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  bank.stop();
  ASSERT_GE(bank.escs()[0].commands_received(), 1u);
  EXPECT_EQ(bank.escs()[0].last_command(), 0);
  EXPECT_EQ(bank.escs()[1].last_command(), 1000);
  EXPECT_EQ(bank.escs()[2].last_command(), 8191);
  EXPECT_EQ(bank.escs()[3].last_command(), -8192);
  EXPECT_EQ(bank.escs()[3].target_thrust_n(), 0.0);  // reverse -> no thrust (unidirectional)
  EXPECT_NEAR(bank.escs()[2].target_thrust_n(), 9.0, 1e-12);
  EXPECT_NEAR(bank.escs()[1].target_thrust_n(), 9.0 * (1000.0 / 8191) * (1000.0 / 8191), 1e-12);
}

TEST(CanEsc, CandumpShowsAllFramesOfAnEightEscCommand) {
  sc::SocketCan tx = sc::SocketCan::open("vcan0");
  dc::RawCommand cmd = ct::sequence_command(3, 8);
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(cmd, {16, 10, 3}, batch));
  ASSERT_EQ(batch.count, 3u);
  const std::string dump =
      run_capture("timeout 20 candump -L -n 3 vcan0", [&](std::atomic<bool>& done) {
        while (!done) {
          tx.send_transfer(batch.view());
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
  // Each frame as cansend/candump -L prints it: ID#DATA, upper-case hex.
  std::string want;
  for (const auto& f : batch.view()) {
    char line[64];
    int n = std::snprintf(line, sizeof line, "%08X#", f.id);
    for (int i = 0; i < f.len; ++i)
      n += std::snprintf(line + n, sizeof line - static_cast<size_t>(n), "%02X", f.data[i]);
    EXPECT_NE(dump.find(line), std::string::npos) << line << "\n" << dump;
  }
  EXPECT_NE(dump.find("1004060A#"), std::string::npos);
}

TEST(CanEsc, WatchdogFiresWhenCommandsStop) {
  // The host runs 4 ESC nodes (ids 20..23) for 4 s; watchdog 100 ms, motor lag 30 ms.
  const std::string host = std::string(PENDANT_ESC_HOST) +
                           " --interface vcan0 --nodes 4 --first-node 20 --duration 4"
                           " --watchdog-timeout 0.1 --time-constant 0.03";
  std::map<int, std::vector<dc::EscStatus>> before_stop, after_stop;
  std::atomic<int> phase{0};  // 0 waiting for host, 1 commanding, 2 stopped
  const std::string summary = run_capture(host, [&](std::atomic<bool>& done) {
    sc::SocketCan can = sc::SocketCan::open("vcan0");
    dc::Decoder dec;
    dc::Transfer t;
    sc::RxFrame rx;
    // Wait until the host is up (its Status frames appear).
    const std::uint64_t t0 = ct::monotonic_ns();
    while (!done && ct::monotonic_ns() - t0 < 3'000'000'000u) {
      if (can.receive(rx, 10) && dec.feed(rx.frame, 0, t).outcome == dc::FeedResult::kComplete &&
          t.kind == dc::MessageKind::kEscStatus) {
        break;
      }
    }
    phase = 1;
    dc::FrameBatch batch;
    dc::RawCommand cmd;
    cmd.count = 4;
    cmd.cmd = {8191, 8191, 8191, 8191};
    std::uint64_t next = ct::monotonic_ns();
    const std::uint64_t stop_at = next + 500'000'000u;  // 0.5 s of full commands at 500 Hz
    std::uint8_t tid = 0;
    std::uint64_t stopped_at = 0;
    while (!done) {
      const std::uint64_t now = ct::monotonic_ns();
      if (phase == 1 && now >= next) {
        dc::encode(cmd, {16, 10, tid++}, batch);
        can.send_transfer(batch.view());
        next += 2'000'000;
        if (now >= stop_at) {
          phase = 2;
          stopped_at = now;
        }
      }
      if (can.receive(rx, 1) && dec.feed(rx.frame, 0, t).outcome == dc::FeedResult::kComplete &&
          t.kind == dc::MessageKind::kEscStatus) {
        if (phase == 1 && now > stop_at - 100'000'000u)
          before_stop[t.source_node].push_back(t.esc_status);
        if (phase == 2 && now > stopped_at + 600'000'000u)
          after_stop[t.source_node].push_back(t.esc_status);
      }
    }
  });
  ASSERT_EQ(phase.load(), 2) << "host never came up or the command phase did not finish";
  for (int node = 20; node < 24; ++node) {
    ASSERT_FALSE(before_stop[node].empty()) << node;
    ASSERT_FALSE(after_stop[node].empty()) << node;
    const dc::EscStatus& running = before_stop[node].back();
    EXPECT_EQ(running.error_count, 0u);
    EXPECT_EQ(running.power_rating_pct, 100);  // full command: throttle 1 after 13 tau
    EXPECT_EQ(running.esc_index, node - 20);
    const dc::EscStatus& tripped = after_stop[node].back();
    EXPECT_EQ(tripped.error_count, 1u) << "watchdog trip reported in Status";
    EXPECT_EQ(tripped.power_rating_pct, 0);  // > 16 tau after the trip
    EXPECT_EQ(tripped.rpm, 0);
  }
  const auto j = nlohmann::json::parse(summary.substr(summary.find('{')));
  ASSERT_EQ(j["escs"].size(), 4u);
  for (const auto& e : j["escs"]) {
    EXPECT_EQ(e["state"], "watchdog");
    EXPECT_EQ(e["watchdog_trips"], 1);
    EXPECT_LT(e["thrust_n"].get<double>(), 1e-6);
    EXPECT_EQ(e["last_command"], 8191);
    EXPECT_GE(e["commands"].get<int>(), 200);
  }
}
