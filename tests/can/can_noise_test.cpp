// Random traffic (cangen) on the bus while 8-ESC commands stream at 500 Hz: no crash, no command
// from the controller decoded wrongly or lost, and the malformed-input counters rise.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "bus_fixture.hpp"

namespace ct = pendant::cantest;

TEST(CanNoise, RandomFramesDoNotDisturbValidTransfers) {
  constexpr std::uint64_t kCommands = 1500;  // 3 s at 500 Hz
  ct::EscBank bank(8);
  pendant::socketcan::SocketCan tx = pendant::socketcan::SocketCan::open("vcan0");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // Bounded generators (-n), all in the background, all about as long as the stream:
  //  - random extended ids, lengths and data;
  //  - RawCommand / esc.Status / NodeStatus ids from other nodes (11, 21) with random data and
  //    lengths: random tail bytes give missing starts, bad toggles, bad CRCs and wrong lengths;
  //  - random standard-id frames (the adapter ignores them).
  const int rc = std::system(
      "(timeout 20 cangen vcan0 -e -g 1 -n 2500 -i &"
      " timeout 20 cangen vcan0 -e -I 1004060B -g 2 -n 1200 -i &"
      " timeout 20 cangen vcan0 -e -I 10040A35 -L 8 -g 3 -n 800 -i &"
      " timeout 20 cangen vcan0 -e -I 1001550B -g 5 -n 500 -i &"
      " timeout 20 cangen vcan0 -g 3 -n 800 -i &"
      " wait) >/dev/null 2>&1 &");
  ASSERT_EQ(rc, 0);
  const ct::SendStats s = ct::send_stream(tx, 8, 500.0, kCommands);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::system("sleep 2");  // let the generators finish (each is bounded by -n and timeout)
  bank.stop();

  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(bank.in_sequence(), kCommands) << "a valid transfer was lost";
  EXPECT_EQ(bank.mismatches(), 0u) << "a command from node 10 was mis-decoded";
  const auto& c = bank.checker_counters();
  std::printf(
      "decoder: transfers %llu malformed %llu (unknown type %llu, missing start %llu, "
      "bad toggle %llu, bad crc %llu, wrong length %llu, interrupted %llu); ignored std "
      "frames (kernel-filtered, so 0) %llu\n",
      static_cast<unsigned long long>(c.transfers), static_cast<unsigned long long>(c.malformed()),
      static_cast<unsigned long long>(c.unknown_type),
      static_cast<unsigned long long>(c.missing_start),
      static_cast<unsigned long long>(c.bad_toggle), static_cast<unsigned long long>(c.bad_crc),
      static_cast<unsigned long long>(c.wrong_length),
      static_cast<unsigned long long>(c.interrupted),
      static_cast<unsigned long long>(bank.socket_counters().rx_ignored));
  EXPECT_GT(c.unknown_type, 0u);
  EXPECT_GT(c.missing_start, 0u);
  EXPECT_GT(c.wrong_length, 0u);
  EXPECT_GT(c.bad_crc + c.bad_toggle + c.interrupted, 0u);
  for (const auto& e : bank.escs()) {
    EXPECT_GE(e.commands_received(), kCommands);  // node 11's random valid commands add to these
    EXPECT_GT(e.decoder_counters().malformed(), 0u);
  }
}
