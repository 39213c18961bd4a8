#include "pendant/rt/stop_signal.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace pendant::rt {
namespace {

bool wait_for(const std::atomic<bool>& flag) {
  for (int i = 0; i < 200 && !flag.load(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return flag.load();
}

TEST(StopSignal, SigtermSetsFlagAndRunsCallback) {
  StopSignal stop;
  std::atomic<bool> called{false};
  stop.on_stop([&] { called = true; });
  EXPECT_FALSE(stop.stop_requested());
  kill(getpid(), SIGTERM);  // delivered to the sigwait thread; the process is not terminated
  EXPECT_TRUE(wait_for(called));
  EXPECT_TRUE(stop.stop_requested());
  EXPECT_EQ(stop.signal_number(), SIGTERM);
}

TEST(StopSignal, RequestStopFromInside) {
  StopSignal stop;
  std::atomic<bool> called{false};
  stop.on_stop([&] { called = true; });
  stop.request_stop();
  EXPECT_TRUE(wait_for(called));
  EXPECT_EQ(stop.signal_number(), 0);
}

}  // namespace
}  // namespace pendant::rt
