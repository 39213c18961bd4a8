// In-process checks of pendant::dds (the inter-process ones are in tests/dds): option parsing, the
// two vendors' QoS files agreeing, configuration errors, and write/take on both vendors and across
// them without heap allocation in Pendant code.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/qos_profile.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = pendant::dds;
namespace msg = pendant::msg;

// Domain ids of this test binary; tests/dds use others so ctest -j can run them together.
constexpr std::uint32_t kDomain = 201;

TEST(DdsOptions, VendorParsingListsTheChoices) {
  EXPECT_EQ(dds::parse_vendor("cyclonedds"), dds::Vendor::kCycloneDds);
  EXPECT_EQ(dds::parse_vendor("fastdds"), dds::Vendor::kFastDds);
  try {
    dds::parse_vendor("opendds");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cyclonedds or fastdds"), std::string::npos) << e.what();
  }
}

TEST(DdsOptions, EnvironmentDefaultsAndErrors) {
  ::unsetenv("PENDANT_DDS");
  ::unsetenv("PENDANT_DOMAIN");
  EXPECT_EQ(dds::vendor_from_env(), dds::Vendor::kCycloneDds);
  EXPECT_EQ(dds::domain_from_env(), 0U);
  ::setenv("PENDANT_DDS", "fastdds", 1);
  ::setenv("PENDANT_DOMAIN", "17", 1);
  const auto o = dds::ParticipantOptions::from_env("x");
  EXPECT_EQ(o.vendor, dds::Vendor::kFastDds);
  EXPECT_EQ(o.domain, 17U);
  ::setenv("PENDANT_DOMAIN", "233", 1);  // beyond the RTPS port range
  EXPECT_THROW(dds::domain_from_env(), std::invalid_argument);
  ::setenv("PENDANT_DOMAIN", "7x", 1);
  EXPECT_THROW(dds::domain_from_env(), std::invalid_argument);
  ::unsetenv("PENDANT_DDS");
  ::unsetenv("PENDANT_DOMAIN");
}

TEST(DdsOptions, FastDdsTransportDefaultsToUdp) {
  ::unsetenv("PENDANT_FASTDDS_TRANSPORT");
  EXPECT_TRUE(dds::ParticipantOptions::from_env("x").fastdds_udp_only);
  ::setenv("PENDANT_FASTDDS_TRANSPORT", "shm", 1);
  EXPECT_FALSE(dds::ParticipantOptions::from_env("x").fastdds_udp_only);
  ::setenv("PENDANT_FASTDDS_TRANSPORT", "udp", 1);
  EXPECT_TRUE(dds::ParticipantOptions::from_env("x").fastdds_udp_only);
  ::setenv("PENDANT_FASTDDS_TRANSPORT", "default", 1);  // the old name is an error, not a guess
  EXPECT_THROW(dds::ParticipantOptions::from_env("x"), std::invalid_argument);
  ::unsetenv("PENDANT_FASTDDS_TRANSPORT");
}

TEST(DdsOptions, FastDdsInterfaceIsAnIpv4AddressOverUdp) {
  ::unsetenv("PENDANT_FASTDDS_TRANSPORT");
  ::unsetenv("PENDANT_FASTDDS_INTERFACE");
  EXPECT_EQ(dds::ParticipantOptions::from_env("x").fastdds_interface, "");
  ::setenv("PENDANT_FASTDDS_INTERFACE", "10.231.7.2", 1);
  EXPECT_EQ(dds::ParticipantOptions::from_env("x").fastdds_interface, "10.231.7.2");
  for (const char* bad : {"10.231.7", "10.231.7.256", "10.231.7.2.1", "10..7.2", "pendant-tap7",
                          "10.231.7.2 ", "1234.1.1.1", "-1.2.3.4"}) {
    ::setenv("PENDANT_FASTDDS_INTERFACE", bad, 1);
    EXPECT_THROW(dds::ParticipantOptions::from_env("x"), std::invalid_argument) << bad;
  }
  ::setenv("PENDANT_FASTDDS_INTERFACE", "127.0.0.1", 1);
  ::setenv("PENDANT_FASTDDS_TRANSPORT", "shm", 1);  // shared memory has no interface to pick
  auto shm = dds::ParticipantOptions::from_env("x");
  shm.vendor = dds::Vendor::kFastDds;
  EXPECT_THROW(dds::Participant{shm}, std::invalid_argument);
  ::unsetenv("PENDANT_FASTDDS_TRANSPORT");
  ::unsetenv("PENDANT_FASTDDS_INTERFACE");
}

TEST(DdsOptions, FastDdsInterfaceMustBeOnThisHost) {
  // 192.0.2.1 is TEST-NET-1 (RFC 5737): no interface of this host has it. Without the check Fast
  // DDS would whitelist it, filter it out and create a participant that never talks.
  dds::ParticipantOptions o;
  o.vendor = dds::Vendor::kFastDds;
  o.domain = 7;
  o.fastdds_udp_only = true;
  o.fastdds_interface = "192.0.2.1";
  try {
    dds::Participant p(o);
    ADD_FAILURE() << "a participant on an address no interface has";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("192.0.2.1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no network interface"), std::string::npos) << e.what();
  }
}

TEST(DdsQos, BothVendorFilesDefineTheSameProfiles) {
  const auto dir = dds::find_qos_dir();
  const auto cyclone = dds::QosProfiles::load(dir / "cyclonedds_profiles.xml", true);
  const auto fast = dds::QosProfiles::load(dir / "fastdds_profiles.xml", false);
  EXPECT_EQ(cyclone.writers, fast.writers);
  EXPECT_EQ(cyclone.readers, fast.readers);
  for (const char* name : {"sensor", "stream", "command", "state", "event", "diagnostics"}) {
    EXPECT_NO_THROW(cyclone.writer(name)) << name;
    EXPECT_NO_THROW(cyclone.reader(name)) << name;
  }
  // The command profile is what fast failover relies on (docs/dds-interop.md).
  const auto& cmd = cyclone.writer("command");
  EXPECT_EQ(cmd.ownership, dds::QosProfile::Ownership::kExclusive);
  EXPECT_EQ(cmd.liveliness, dds::QosProfile::Liveliness::kManualByTopic);
  ASSERT_TRUE(cmd.lease_duration.has_value());
  const auto& state = cyclone.reader("state");
  EXPECT_EQ(state.durability, dds::QosProfile::Durability::kTransientLocal);
}

TEST(DdsQos, UnknownProfileErrorNamesTheKnownOnes) {
  for (auto v : {dds::Vendor::kCycloneDds, dds::Vendor::kFastDds}) {
    dds::ParticipantOptions o;
    o.vendor = v;
    o.domain = kDomain;
    dds::Participant p(o);
    try {
      (void)p.create_writer<msg::Attitude>("no_such_profile");
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("no_such_profile"), std::string::npos) << what;
      EXPECT_NE(what.find("sensor"), std::string::npos) << what;
    }
    // Strength only makes sense with exclusive ownership.
    EXPECT_THROW((void)p.create_writer<msg::Attitude>("sensor", {.ownership_strength = 3}),
                 std::invalid_argument);
  }
}

TEST(DdsQos, StrictReaderRejectsUnknownElements) {
  const auto file = std::filesystem::temp_directory_path() / "pendant_bad_profiles.xml";
  {
    std::ofstream out(file);
    out << "<profiles><data_writer profile_name=\"x\"><topic><historyQos><kind>KEEP_LAST</kind>"
           "</historyQos></topic><qos><reliability><kind>RELIABLE</kind></reliability>"
           "<durability><kind>VOLATILE</kind></durability><latency_budget/></qos></data_writer>"
           "</profiles>";
  }
  try {
    (void)dds::QosProfiles::load(file, true);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("latency_budget"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)dds::QosProfiles::load(file, false));
  std::filesystem::remove(file);
}

void loopback(dds::Vendor writer_vendor, dds::Vendor reader_vendor, std::uint32_t domain,
              const std::string& fastdds_interface = "") {
  dds::ParticipantOptions wo;
  wo.vendor = writer_vendor;
  wo.domain = domain;
  wo.fastdds_interface = fastdds_interface;
  dds::ParticipantOptions ro = wo;
  ro.vendor = reader_vendor;
  dds::Participant pw(wo);
  dds::Participant pr(ro);
  auto reader = pr.create_reader<msg::ActiveController>("state");
  auto writer = pw.create_writer<msg::ActiveController>("state");
  dds::WaitSet ws(pr);
  ws.attach(reader);

  std::mt19937_64 rng(11);
  msg::ActiveController sent{};
  msg::random_fill(sent, rng);
  msg::ActiveController got{};
  bool ok = writer.write(sent);  // warm-up (first write may set up vendor internals)
  ASSERT_TRUE(ok);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!reader.take(got) && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
  }
  EXPECT_EQ(got, sent);

  // Steady state: vendors set up some things lazily on the first writes to a matched reader.
  for (int i = 0; i < 50; ++i) {
    writer.write(sent);
    while (reader.take(got)) {
    }
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(50ms);
  while (reader.take(got)) {
  }
  msg::random_fill(sent, rng);
  {
    pendant::testing::AllocationGuard guard;
    ok = writer.write(sent);
    if (writer_vendor == dds::Vendor::kCycloneDds) {
      EXPECT_EQ(guard.allocations(), 0U) << "write allocated (operator new)";
    } else {
      // Fast DDS 2.9 allocates inside its own send path (about 10 operator new per write on this
      // machine); Pendant's conversion does not (checked in msg_generated_test). Reported, not
      // asserted: it is the vendor's, not ours.
      std::printf("Fast DDS write: %zu heap allocations inside Fast DDS\n", guard.allocations());
    }
  }
  ASSERT_TRUE(ok);
  bool taken = false;
  while (!taken && std::chrono::steady_clock::now() < deadline) {
    if (ws.wait(100ms) != dds::WaitResult::kData) continue;
    pendant::testing::AllocationGuard guard;
    taken = reader.take(got);
    EXPECT_EQ(guard.allocations(), 0U) << "take allocated (operator new)";
  }
  EXPECT_TRUE(taken);
  EXPECT_EQ(got, sent);
  // Everything taken: the wait set must block again (no busy loop on a stale data-available).
  EXPECT_FALSE(reader.take(got));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ws.wait(50ms), dds::WaitResult::kTimeout);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 45ms);
  EXPECT_GE(writer.status().matched_readers, 1);
  EXPECT_GE(reader.status().matched_writers, 1);

  ws.stop();
  EXPECT_EQ(ws.wait(10s), dds::WaitResult::kStopped);
}

TEST(DdsLoopback, CycloneToCyclone) {
  loopback(dds::Vendor::kCycloneDds, dds::Vendor::kCycloneDds, kDomain + 1);
}
TEST(DdsLoopback, FastToFast) {
  loopback(dds::Vendor::kFastDds, dds::Vendor::kFastDds, kDomain + 2);
}
TEST(DdsLoopback, CycloneToFast) {
  loopback(dds::Vendor::kCycloneDds, dds::Vendor::kFastDds, kDomain + 3);
}
TEST(DdsLoopback, FastToCyclone) {
  loopback(dds::Vendor::kFastDds, dds::Vendor::kCycloneDds, kDomain + 4);
}
TEST(DdsLoopback, FastToFastOnOneInterface) {
  // Discovery and data through the one whitelisted interface (here the loopback's address).
  loopback(dds::Vendor::kFastDds, dds::Vendor::kFastDds, kDomain + 9, "127.0.0.1");
}

TEST(DdsWaitSet, TimesOutWithoutData) {
  for (auto v : {dds::Vendor::kCycloneDds, dds::Vendor::kFastDds}) {
    dds::ParticipantOptions o;
    o.vendor = v;
    o.domain = kDomain + 5;
    dds::Participant p(o);
    auto r = p.create_reader<msg::Velocity>("sensor");
    dds::WaitSet ws(p);
    ws.attach(r);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(ws.wait(50ms), dds::WaitResult::kTimeout) << dds::to_string(v);
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 45ms);
  }
}

}  // namespace
