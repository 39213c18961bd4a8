// Pins the wire form of idl/px4's px4_msgs types to PX4's (independent facts: the sizes and layout
// of PX4's msg/*.msg under XCDR1 as issue 18 and idl/px4/README.md state them: fields in .msg
// order, each aligned to its own size, little endian, keyless). Both vendors' serializers are
// asked: Fast DDS through the generated TopicDataType, Cyclone through its CDR stream writer on the
// idlc descriptor. Also: type names on the wire, and the neutral <-> vendor round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "pendant/msg/px4_topics.hpp"

namespace px4_wire_test {  // px4_msgs_wire_cyclone.cpp
std::vector<std::uint8_t> cyclone_serialize(const void* descriptor, const void* sample);
std::size_t cyclone_sample_size(const void* descriptor);
std::uint32_t cyclone_nkeys(const void* descriptor);
const char* cyclone_type_name(const void* descriptor);
}  // namespace px4_wire_test

namespace {

using namespace px4_wire_test;
namespace px4 = pendant::msg::px4;
using pendant::msg::Traits;
using Bytes = std::vector<std::uint8_t>;

template <typename T>
Bytes fastdds_bytes(const T& sample) {
  const auto& ops = Traits<T>::ops();
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(
      static_cast<eprosima::fastdds::dds::TopicDataType*>(ops.new_fastdds_type()));
  void* data = type->createData();
  ops.to_fastdds(&sample, data);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type->m_typeSize);
  EXPECT_TRUE(type->serialize(data, &payload));
  type->deleteData(data);
  // Encapsulation header: CDR_LE (0x0001), options 0 (XCDR1, RTPS 2.3 table 10.3).
  EXPECT_GE(payload.length, 4U);
  EXPECT_EQ(payload.data[0], 0x00);
  EXPECT_EQ(payload.data[1], 0x01);
  return Bytes(payload.data + 4, payload.data + payload.length);
}

template <typename T>
Bytes cyclone_bytes(const T& sample) {
  const auto& ops = Traits<T>::ops();
  std::vector<std::max_align_t> c(
      cyclone_sample_size(ops.cyclone_descriptor) / sizeof(std::max_align_t) + 1);
  ops.to_cyclone(&sample, c.data());
  return cyclone_serialize(ops.cyclone_descriptor, c.data());
}

template <typename V>
void expect_at(const Bytes& b, std::size_t offset, const V& value, const char* field) {
  ASSERT_LE(offset + sizeof(V), b.size()) << field;
  V got{};
  std::memcpy(&got, b.data() + offset, sizeof(V));  // the host (x86-64, aarch64) is little endian
  EXPECT_EQ(std::memcmp(&got, &value, sizeof(V)), 0) << field << " at offset " << offset;
}

template <typename T, typename Check>
void both_vendors(const T& sample, std::size_t size, const char* type_name, Check check) {
  EXPECT_EQ(Traits<T>::kTypeName, type_name);
  const auto& ops = Traits<T>::ops();
  EXPECT_STREQ(cyclone_type_name(ops.cyclone_descriptor), type_name);
  EXPECT_EQ(cyclone_nkeys(ops.cyclone_descriptor), 0U) << "keyless";
  const Bytes fd = fastdds_bytes(sample);
  const Bytes cy = cyclone_bytes(sample);
  EXPECT_EQ(fd.size(), size) << type_name << " Fast DDS";
  // Cyclone does not pad the end of a final type; Fast DDS may pad to 4 bytes.
  EXPECT_EQ(cy.size(), size) << type_name << " Cyclone";
  check(fd);
  check(cy);
}

TEST(Px4MsgsWire, VehicleAttitudeIs49BytesInMsgOrder) {
  px4::VehicleAttitude a{};
  a.timestamp = 0x0102030405060708ULL;
  a.timestamp_sample = 0x1112131415161718ULL;
  a.q = {1.0F, 0.25F, -0.5F, 0.125F};
  a.delta_q_reset = {2.0F, 3.0F, 4.0F, 5.0F};
  a.quat_reset_counter = 0xA5;
  both_vendors(a, 49, "px4_msgs::msg::dds_::VehicleAttitude_", [&](const Bytes& b) {
    expect_at(b, 0, a.timestamp, "timestamp");
    expect_at(b, 8, a.timestamp_sample, "timestamp_sample");
    expect_at(b, 16, a.q, "q");
    expect_at(b, 32, a.delta_q_reset, "delta_q_reset");
    expect_at(b, 48, a.quat_reset_counter, "quat_reset_counter");
  });
}

TEST(Px4MsgsWire, VehicleAngularVelocityIs40Bytes) {
  px4::VehicleAngularVelocity v{};
  v.timestamp = 7;
  v.timestamp_sample = 0xFFEEDDCCBBAA9988ULL;
  v.xyz = {0.5F, -1.5F, 2.5F};
  v.xyz_derivative = {10.0F, 20.0F, 30.0F};
  both_vendors(v, 40, "px4_msgs::msg::dds_::VehicleAngularVelocity_", [&](const Bytes& b) {
    expect_at(b, 0, v.timestamp, "timestamp");
    expect_at(b, 8, v.timestamp_sample, "timestamp_sample");
    expect_at(b, 16, v.xyz, "xyz");
    expect_at(b, 28, v.xyz_derivative, "xyz_derivative");
  });
}

TEST(Px4MsgsWire, VehicleOdometryIs114BytesWithEachFieldAlignedToItsSize) {
  px4::VehicleOdometry o{};
  o.timestamp = 1;
  o.timestamp_sample = 2;
  o.pose_frame = 1;
  o.position = {1.0F, 2.0F, 3.0F};
  o.q = {0.5F, 0.5F, 0.5F, 0.5F};
  o.velocity_frame = 3;
  o.velocity = {-1.0F, -2.0F, -3.0F};
  o.angular_velocity = {0.1F, 0.2F, 0.3F};
  o.position_variance = {4.0F, 5.0F, 6.0F};
  o.orientation_variance = {7.0F, 8.0F, 9.0F};
  o.velocity_variance = {10.0F, 11.0F, 12.0F};
  o.reset_counter = 0x5A;
  o.quality = -3;
  both_vendors(o, 114, "px4_msgs::msg::dds_::VehicleOdometry_", [&](const Bytes& b) {
    expect_at(b, 16, o.pose_frame, "pose_frame");
    expect_at(b, 20, o.position, "position (aligned to 4 after the u8)");
    expect_at(b, 32, o.q, "q");
    expect_at(b, 48, o.velocity_frame, "velocity_frame");
    expect_at(b, 52, o.velocity, "velocity");
    expect_at(b, 64, o.angular_velocity, "angular_velocity");
    expect_at(b, 76, o.position_variance, "position_variance");
    expect_at(b, 88, o.orientation_variance, "orientation_variance");
    expect_at(b, 100, o.velocity_variance, "velocity_variance");
    expect_at(b, 112, o.reset_counter, "reset_counter");
    expect_at(b, 113, o.quality, "quality");
  });
}

TEST(Px4MsgsWire, SensorCombinedIs48Bytes) {
  px4::SensorCombined s{};
  s.timestamp = 3;
  s.gyro_rad = {1.0F, 2.0F, 3.0F};
  s.gyro_integral_dt = 4000;
  s.accelerometer_timestamp_relative = -12;
  s.accelerometer_m_s2 = {0.0F, 0.0F, -9.81F};
  s.accelerometer_integral_dt = 4001;
  s.accelerometer_clipping = 1;
  s.gyro_clipping = 2;
  s.accel_calibration_count = 3;
  s.gyro_calibration_count = 4;
  both_vendors(s, 48, "px4_msgs::msg::dds_::SensorCombined_", [&](const Bytes& b) {
    expect_at(b, 8, s.gyro_rad, "gyro_rad");
    expect_at(b, 20, s.gyro_integral_dt, "gyro_integral_dt");
    expect_at(b, 24, s.accelerometer_timestamp_relative, "accelerometer_timestamp_relative");
    expect_at(b, 28, s.accelerometer_m_s2, "accelerometer_m_s2");
    expect_at(b, 40, s.accelerometer_integral_dt, "accelerometer_integral_dt");
    expect_at(b, 44, s.accelerometer_clipping, "accelerometer_clipping");
    expect_at(b, 47, s.gyro_calibration_count, "gyro_calibration_count");
  });
}

TEST(Px4MsgsWire, ActuatorMotorsIs68BytesAndCarriesNaN) {
  px4::ActuatorMotors m{};
  m.timestamp = 5;
  m.timestamp_sample = 6;
  m.reversible_flags = 0x0F0F;
  for (std::size_t i = 0; i < m.control.size(); ++i) m.control[i] = 0.05F * static_cast<float>(i);
  m.control[11] = std::numeric_limits<float>::quiet_NaN();
  both_vendors(m, 68, "px4_msgs::msg::dds_::ActuatorMotors_", [&](const Bytes& b) {
    expect_at(b, 16, m.reversible_flags, "reversible_flags");
    expect_at(b, 20, m.control, "control (aligned to 4 after the u16)");
  });
}

TEST(Px4MsgsWire, OffboardControlModeIsATimestampAndSevenBooleans) {
  px4::OffboardControlMode c{};
  c.timestamp = 0xABCDEF;
  c.direct_actuator = true;
  c.body_rate = true;
  both_vendors(c, 15, "px4_msgs::msg::dds_::OffboardControlMode_", [&](const Bytes& b) {
    expect_at(b, 0, c.timestamp, "timestamp");
    const std::uint8_t flags[7] = {0, 0, 0, 0, 1, 0, 1};  // position .. direct_actuator
    for (std::size_t i = 0; i < 7; ++i) expect_at(b, 8 + i, flags[i], "boolean");
  });
}

template <typename T>
void round_trip() {
  std::mt19937_64 rng(11);
  T in{};
  random_fill(in, rng);  // found by ADL in pendant::msg::px4
  const auto& ops = Traits<T>::ops();
  std::vector<std::max_align_t> cy(
      cyclone_sample_size(ops.cyclone_descriptor) / sizeof(std::max_align_t) + 1);
  T out{};
  ops.to_cyclone(&in, cy.data());
  ops.from_cyclone(cy.data(), &out);
  EXPECT_EQ(in, out) << Traits<T>::kTypeName;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(
      static_cast<eprosima::fastdds::dds::TopicDataType*>(ops.new_fastdds_type()));
  void* fd = type->createData();
  T out_fd{};
  ops.to_fastdds(&in, fd);
  ops.from_fastdds(fd, &out_fd);
  type->deleteData(fd);
  EXPECT_EQ(in, out_fd) << Traits<T>::kTypeName;
  EXPECT_TRUE(Traits<T>::kTopicName.starts_with("rt/fmu/")) << Traits<T>::kTopicName;
}

TEST(Px4MsgsWire, EveryPx4TopicRoundTripsThroughBothVendors) {
  std::apply([](auto... t) { (round_trip<decltype(t)>(), ...); }, pendant::msg::Px4Topics{});
  EXPECT_EQ(std::tuple_size_v<pendant::msg::Px4Topics>, 6U);
}

}  // namespace
