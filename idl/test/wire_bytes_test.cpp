// Both vendors put the same bytes on the wire for every topic type: each vendor's own serialiser
// (Cyclone's dds_stream_write with the idlc descriptor, XCDR1; Fast DDS's generated PubSubType)
// writes the same random sample, and the two byte strings must be equal (Fast DDS's 4-byte
// encapsulation header aside). Enums in particular are 4 bytes, the value of the enumerator in
// declaration order, as a uint32 (docs/dds-interop.md): MotorThrusts ends with arm_state and
// zero_reason, checked byte by byte.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <dds/dds.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "pendant/msg/all.hpp"

namespace pendant::wire_test {
std::vector<std::uint8_t> cyclone_stream_bytes(const void* sample, const void* descriptor);
}

namespace {

using pendant::msg::Traits;

template <typename T>
std::vector<std::uint8_t> cyclone_bytes(const T& sample) {
  const auto& ops = Traits<T>::ops();
  const auto* desc = static_cast<const dds_topic_descriptor_t*>(ops.cyclone_descriptor);
  std::vector<std::max_align_t> c(desc->m_size / sizeof(std::max_align_t) + 1);  // plain memory
  ops.to_cyclone(&sample, c.data());
  return pendant::wire_test::cyclone_stream_bytes(c.data(), ops.cyclone_descriptor);
}

template <typename T>
std::vector<std::uint8_t> fastdds_bytes(const T& sample) {
  const auto& ops = Traits<T>::ops();
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(
      static_cast<eprosima::fastdds::dds::TopicDataType*>(ops.new_fastdds_type()));
  void* data = type->createData();
  ops.to_fastdds(&sample, data);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type->m_typeSize);
  const bool ok = type->serialize(data, &payload);
  type->deleteData(data);
  if (!ok || payload.length < 4) return {};
  return {payload.data + 4, payload.data + payload.length};  // after the encapsulation header
}

template <typename T>
void same_bytes() {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 3; ++k) {
    T sample{};
    pendant::msg::random_fill(sample, rng);
    const auto cy = cyclone_bytes(sample);
    const auto fd = fastdds_bytes(sample);
    ASSERT_FALSE(cy.empty()) << Traits<T>::kTypeName;
    EXPECT_EQ(cy, fd) << Traits<T>::kTypeName << ": " << cy.size() << " bytes (Cyclone) vs "
                      << fd.size() << " (Fast DDS)";
  }
}

}  // namespace

TEST(WireBytes, BothVendorsWriteTheSameBytesForEveryTopic) {
  std::apply([](auto... t) { (same_bytes<decltype(t)>(), ...); }, pendant::msg::AllTopics{});
}

TEST(WireBytes, EnumsAreFourByteEnumeratorValues) {
  namespace msg = pendant::msg;
  msg::MotorThrusts m{};
  m.arm_state = msg::ArmState::ARM_FAILSAFE;                 // third enumerator: 2
  m.zero_reason = msg::ZeroReason::ZERO_NON_FINITE_COMMAND;  // sixth: 5
  for (const auto& bytes : {cyclone_bytes(m), fastdds_bytes(m)}) {
    ASSERT_GE(bytes.size(), 8U);
    // The last two members, after double arrays (so 4-byte aligned, no padding): little-endian
    // uint32 2 and 5 on this x86 host.
    const std::uint8_t tail[8] = {2, 0, 0, 0, 5, 0, 0, 0};
    EXPECT_EQ(std::memcmp(bytes.data() + bytes.size() - 8, tail, 8), 0);
  }
  EXPECT_EQ(msg::kArmStateCount, 3U);
  EXPECT_EQ(msg::kZeroReasonCount, 7U);
}
