// 4, 6 and 8 ESCs (1, 2 and 3 frames per command) at 500 Hz for 10 s over vcan0: every transfer
// arrives, in order, with its values, and every ESC node took every command.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "bus_fixture.hpp"

namespace ct = pendant::cantest;

namespace {

void run_no_loss(std::size_t n_escs, std::size_t frames_per_command) {
  constexpr double kRateHz = 500.0;
  constexpr std::uint64_t kCommands = 5000;  // 10 s
  ct::EscBank bank(n_escs);
  pendant::socketcan::SocketCan tx = pendant::socketcan::SocketCan::open("vcan0");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const ct::SendStats s = ct::send_stream(tx, n_escs, kRateHz, kCommands);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // drain
  bank.stop();

  std::printf(
      "escs %zu: sent %llu transfers, %llu frames, dropped %llu, worst pacing lateness %.2f ms\n",
      n_escs, static_cast<unsigned long long>(s.transfers),
      static_cast<unsigned long long>(s.frames_sent), static_cast<unsigned long long>(s.dropped),
      s.max_late_ms);
  EXPECT_EQ(s.frames_sent, kCommands * frames_per_command);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(bank.in_sequence(), kCommands) << "transfers lost or out of order";
  EXPECT_EQ(bank.mismatches(), 0u);
  EXPECT_EQ(bank.checker_counters().malformed(), 0u);
  EXPECT_EQ(bank.socket_counters().rx_kernel_drops, 0u);
  const pendant::dronecan::RawCommand last = ct::sequence_command(kCommands - 1, n_escs);
  for (const auto& e : bank.escs()) {
    EXPECT_EQ(e.commands_received(), kCommands) << "esc " << int{e.config().esc_index};
    EXPECT_EQ(e.last_command(), last.cmd[e.config().esc_index]);
    EXPECT_EQ(e.watchdog_trips(), 0u);
  }
}

}  // namespace

TEST(CanNoLoss, FourEscsSingleFrame) {
  run_no_loss(4, 1);
}
TEST(CanNoLoss, SixEscsTwoFrames) {
  run_no_loss(6, 2);
}
TEST(CanNoLoss, EightEscsThreeFrames) {
  run_no_loss(8, 3);
}
