// CAN_RAW on vcan0 (run through launch/with-bus: native vcan or a guest).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "pendant/dronecan/codec.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace sc = pendant::socketcan;
namespace dc = pendant::dronecan;

namespace {
std::uint64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(t.tv_nsec);
}
}  // namespace

TEST(SocketCanVcan, FrameArrivesWithKernelTimestamp) {
  sc::SocketCan tx = sc::SocketCan::open("vcan0");
  sc::SocketCan rx = sc::SocketCan::open("vcan0");
  sc::CanFrame f;
  f.id = 0x1004060A;
  f.len = 8;
  const std::uint8_t bytes[8] = {0x00, 0x03, 0xa0, 0x3f, 0xf7, 0xc0, 0x20, 0xc0};
  std::memcpy(f.data, bytes, 8);
  const std::uint64_t before = realtime_ns();
  ASSERT_EQ(tx.send(f), sc::SendResult::kSent);
  sc::RxFrame r;
  ASSERT_TRUE(rx.receive(r, 2000));
  const std::uint64_t after = realtime_ns();
  EXPECT_EQ(r.frame.id, 0x1004060Au);
  ASSERT_EQ(r.frame.len, 8);
  EXPECT_EQ(std::memcmp(r.frame.data, bytes, 8), 0);
  EXPECT_GE(r.timestamp_ns, before);
  EXPECT_LE(r.timestamp_ns, after);
  EXPECT_FALSE(tx.receive(r, 0)) << "own frames are not looped back by default";
}

TEST(SocketCanVcan, FiltersSelectDataTypes) {
  sc::Options only_raw;
  only_raw.filters.push_back({dc::make_message_id(0, 1030, 0), 0x00FFFF00u});  // type id bits
  sc::SocketCan rx = sc::SocketCan::open("vcan0", only_raw);
  sc::SocketCan tx = sc::SocketCan::open("vcan0");
  sc::CanFrame status;
  status.id = dc::make_message_id(16, 1034, 20);
  status.len = 1;
  sc::CanFrame raw;
  raw.id = dc::make_message_id(16, 1030, 10);
  raw.len = 1;
  ASSERT_EQ(tx.send(status), sc::SendResult::kSent);
  ASSERT_EQ(tx.send(raw), sc::SendResult::kSent);
  sc::RxFrame r;
  ASSERT_TRUE(rx.receive(r, 2000));
  EXPECT_EQ(r.frame.id, raw.id);
  EXPECT_FALSE(rx.receive(r, 50));
}

TEST(SocketCanVcan, StandardFramesFromCansendAreIgnoredExtendedAccepted) {
  sc::SocketCan rx = sc::SocketCan::open("vcan0");
  ASSERT_EQ(std::system("cansend vcan0 123#0102"), 0);
  ASSERT_EQ(std::system("cansend vcan0 1004060A#0003A03FF7C020C0"), 0);
  sc::RxFrame r;
  ASSERT_TRUE(rx.receive(r, 2000));
  EXPECT_EQ(r.frame.id, 0x1004060Au);
  EXPECT_EQ(r.frame.data[1], 0x03);
}

TEST(SocketCanVcan, ErrorFramesReportBusOff) {
  sc::SocketCan rx = sc::SocketCan::open("vcan0");
  // vcan has no controller, so inject the error frame a driver would report, from a raw socket.
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(fd, 0);
  sc::SocketCan injector = sc::SocketCan::adopt(fd, "injector");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex("vcan0"));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  e.len = CAN_ERR_DLC;
  ASSERT_EQ(::write(fd, &e, sizeof e), static_cast<ssize_t>(sizeof e));
  sc::RxFrame r;
  for (int i = 0; i < 20 && rx.counters().error_frames == 0; ++i) rx.receive(r, 100);
  EXPECT_EQ(rx.counters().error_frames, 1u);
  EXPECT_TRUE(rx.bus_state().bus_off);
  EXPECT_EQ(rx.counters().bus_off_events, 1u);
  e.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  ASSERT_EQ(::write(fd, &e, sizeof e), static_cast<ssize_t>(sizeof e));
  for (int i = 0; i < 20 && rx.counters().error_frames < 2; ++i) rx.receive(r, 100);
  EXPECT_FALSE(rx.bus_state().bus_off);
}
