// The transmit drop policy, natively: a full AF_UNIX datagram socketpair answers EAGAIN just as a
// full CAN socket buffer does, so the adapter's "drop and count, never block" path is exercised
// without a CAN kernel.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>

#include "pendant/socketcan/socketcan.hpp"

namespace sc = pendant::socketcan;

TEST(SocketCanDropPolicy, FullQueueDropsAndCountsWithoutBlocking) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_DGRAM, 0, sv), 0);
  const int small = 4096;
  ::setsockopt(sv[0], SOL_SOCKET, SO_SNDBUF, &small, sizeof small);
  sc::SocketCan tx = sc::SocketCan::adopt(sv[0], "pair");
  sc::SocketCan rx = sc::SocketCan::adopt(sv[1], "pair-peer");

  sc::CanFrame f;
  f.id = 0x1004060A;
  f.len = 8;
  int sent = 0;
  for (int i = 0; i < 100000; ++i) {  // nobody reads: the queue fills and sends start dropping
    if (tx.send(f) == sc::SendResult::kDropped) break;
    ++sent;
  }
  EXPECT_GT(sent, 0);
  EXPECT_EQ(tx.counters().tx_dropped, 1u);
  EXPECT_EQ(tx.counters().tx_frames, static_cast<std::uint64_t>(sent));

  // A 3-frame transfer that cannot go out: all three counted as dropped, none sent.
  std::array<sc::CanFrame, 3> transfer{f, f, f};
  EXPECT_EQ(tx.send_transfer(transfer), 0u);
  EXPECT_EQ(tx.counters().tx_dropped, 4u);

  // The frames that did go out arrive intact and in order.
  sc::RxFrame r;
  ASSERT_TRUE(rx.receive(r, 100));
  EXPECT_EQ(r.frame.id, 0x1004060Au);
  EXPECT_EQ(r.frame.len, 8);
}

TEST(SocketCanOpen, MissingInterfaceThrowsNamingIt) {
  try {
    sc::SocketCan::open("nosuchcan0");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchcan0"), std::string::npos) << e.what();
  }
}
