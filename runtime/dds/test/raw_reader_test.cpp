// pendant::dds::RawReaders in-process, on both vendors and across them: the bytes a raw reader
// hands out are the sample's CDR as sent (the XCDR1 little-endian encapsulation header, then a body
// that Fast DDS's generated type deserializes back into the written sample), keyed topics keep
// their instances, and samples larger than the caller's buffer are reported, not copied.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <array>
#include <cstring>
#include <random>
#include <thread>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/raw_reader.hpp"
#include "pendant/msg/all.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = pendant::dds;
namespace msg = pendant::msg;
namespace fdds = eprosima::fastdds::dds;

constexpr std::uint32_t kDomain = 211;

template <typename T>
std::vector<std::string> differences(const T& a, const T& b) {
  std::vector<std::string> d;
  msg::diff(a, b, "", d);
  return d;
}

/// Decodes raw CDR with Fast DDS's generated type support (an independent decoder of the bytes).
template <msg::TopicType T>
T decode(const std::uint8_t* data, std::size_t n) {
  const auto& ops = msg::Traits<T>::ops();
  std::unique_ptr<fdds::TopicDataType> type(
      static_cast<fdds::TopicDataType*>(ops.new_fastdds_type()));
  eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(n));
  std::memcpy(p.data, data, n);
  p.length = static_cast<std::uint32_t>(n);
  void* sample = type->createData();
  EXPECT_TRUE(type->deserialize(&p, sample));
  T out{};
  ops.from_fastdds(sample, &out);
  type->deleteData(sample);
  return out;
}

struct Pair {
  dds::Vendor writer, reader;
};

class RawReaderTest : public ::testing::TestWithParam<Pair> {};

TEST_P(RawReaderTest, BytesAreTheCdrAsSent) {
  dds::ParticipantOptions wo;
  wo.vendor = GetParam().writer;
  wo.domain = kDomain;
  dds::ParticipantOptions ro = wo;
  ro.vendor = GetParam().reader;
  dds::Participant wp(wo);
  dds::Participant rp(ro);
  dds::RawReaders raw(rp);
  const auto i_est =
      raw.add(msg::Traits<msg::JointStateEstimate>::ops(), "pendant/estimate", "stream");
  const auto i_cmd =
      raw.add(msg::Traits<msg::WrenchCommand>::ops(), "pendant/control/wrench", "command");
  auto w_est = wp.create_writer<msg::JointStateEstimate>("stream");
  dds::WriterOptions own;
  own.ownership_strength = 5;
  auto w_cmd = wp.create_writer<msg::WrenchCommand>("command", own);

  std::mt19937_64 rng(7);
  msg::JointStateEstimate e{};
  msg::random_fill(e, rng);
  msg::WrenchCommand c{};
  msg::random_fill(c, rng);
  c.channel = 3;
  std::array<std::uint8_t, 4096> buf{};
  std::array<std::uint8_t, 16> small{};
  bool got_est = false, got_cmd = false, small_reported = false;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!(got_est && got_cmd && small_reported) && std::chrono::steady_clock::now() < deadline) {
    w_est.write(e);
    w_cmd.write(c);
    raw.wait(50ms);
    if (!got_est) {
      if (const std::size_t n = raw.take(i_est, buf)) {
        ASSERT_LE(n, buf.size());
        EXPECT_EQ(buf[0], 0x00);  // CDR_LE encapsulation (big-endian id 0x0001)
        EXPECT_EQ(buf[1], 0x01);
        EXPECT_TRUE(differences(decode<msg::JointStateEstimate>(buf.data(), n), e).empty());
        got_est = true;
      }
    } else if (!small_reported) {
      if (const std::size_t n = raw.take(i_est, small)) {
        EXPECT_GT(n, small.size());  // too large for the buffer: size reported, nothing copied
        small_reported = true;
      }
    }
    if (!got_cmd) {
      if (const std::size_t n = raw.take(i_cmd, buf)) {
        ASSERT_LE(n, buf.size());
        const auto d = decode<msg::WrenchCommand>(buf.data(), n);
        EXPECT_TRUE(differences(d, c).empty());
        EXPECT_EQ(d.channel, 3U);
        got_cmd = true;
      }
    }
  }
  EXPECT_TRUE(got_est);
  EXPECT_TRUE(got_cmd);
  EXPECT_TRUE(small_reported);
  EXPECT_GE(raw.status(i_est).matched_writers, 1);
  raw.stop();
  EXPECT_EQ(raw.wait(1s), dds::WaitResult::kStopped);
}

INSTANTIATE_TEST_SUITE_P(Vendors, RawReaderTest,
                         ::testing::Values(Pair{dds::Vendor::kCycloneDds, dds::Vendor::kCycloneDds},
                                           Pair{dds::Vendor::kFastDds, dds::Vendor::kFastDds},
                                           Pair{dds::Vendor::kCycloneDds, dds::Vendor::kFastDds},
                                           Pair{dds::Vendor::kFastDds, dds::Vendor::kCycloneDds}),
                         [](const auto& param_info) {
                           return std::string(dds::to_string(param_info.param.writer)) + "_to_" +
                                  std::string(dds::to_string(param_info.param.reader));
                         });

TEST(RawReaders, TypedSupportOnTheSameParticipantIsRefused) {
  dds::ParticipantOptions o;
  o.vendor = dds::Vendor::kFastDds;
  o.domain = kDomain;
  dds::Participant p(o);
  auto r = p.create_reader<msg::Velocity>("sensor");
  dds::RawReaders raw(p);
  EXPECT_THROW(raw.add(msg::Traits<msg::Velocity>::ops(), "pendant/sensors/velocity", "sensor"),
               std::invalid_argument);
  EXPECT_THROW(raw.add(msg::Traits<msg::Attitude>::ops(), "pendant/sensors/attitude", "nope"),
               std::invalid_argument);
}

}  // namespace
