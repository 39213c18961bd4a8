// StopOnSignal turns SIGTERM into WaitSet::stop(). Its own binary: the signal mask must be set
// before any vendor thread exists (a thread that does not block SIGTERM would take the default
// action and end the process).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/sensors.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = pendant::dds;

TEST(StopOnSignal, SigtermStopsTheWaitSetOfBothVendors) {
  dds::StopOnSignal stop;  // before any participant: vendor threads inherit the blocked mask
  dds::ParticipantOptions oc;
  oc.domain = 207;
  dds::ParticipantOptions of = oc;
  of.vendor = dds::Vendor::kFastDds;
  dds::Participant pc(oc);
  dds::Participant pf(of);
  auto rc = pc.create_reader<pendant::msg::Attitude>("sensor");
  auto rf = pf.create_reader<pendant::msg::Attitude>("sensor");
  dds::WaitSet wc(pc);
  dds::WaitSet wf(pf);
  wc.attach(rc);
  wf.attach(rf);
  stop.attach(wc);
  stop.attach(wf);
  EXPECT_FALSE(stop.requested());
  EXPECT_EQ(wc.wait(10ms), dds::WaitResult::kTimeout);
  ASSERT_EQ(::kill(::getpid(), SIGTERM), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(wc.wait(10s), dds::WaitResult::kStopped);
  EXPECT_EQ(wf.wait(10s), dds::WaitResult::kStopped);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);  // woken, not timed out
  EXPECT_TRUE(stop.requested());
}

}  // namespace
