// imu_ingest --fc px4 (ingest.source: px4): PX4's vehicle_attitude, vehicle_angular_velocity and
// vehicle_odometry as the Micro XRCE-DDS Agent publishes them (idl/px4, topics rt/[<ns>/]fmu/out/
// <name>[_v<N>], QoS profile px4_out) -> core/ingest's Px4Ingest (clock mapping, frames,
// validation) -> the same Measurement the stack's own sensor topics give.
//
// The Measurement's header is that of a sensor sample: timestamp_sample and timestamp are PX4's
// sample and publish times mapped onto CLOCK_MONOTONIC, and its seq (hence every derived sample's
// source_seq) is PX4's timestamp_sample in microseconds, PX4's own identity of the sample. So
// esc_output --output px4 can put the attitude sample's PX4 time into ActuatorMotors'
// timestamp_sample ("the data this control response is based on") without knowing the mapping.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/px4_topic.hpp"
#include "pendant/ingest/ingest_config.hpp"
#include "pendant/ingest/px4_ingest.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/msg/px4_msgs.hpp"

namespace pendant::imu_ingest {

class Px4Source {
 public:
  /// Receives each accepted sample as a Measurement (header, flags and values filled; seq,
  /// timestamp and rejected_count are the publisher's).
  class Sink {
   public:
    virtual ~Sink() = default;
    virtual void publish(msg::Measurement& m) noexcept = 0;
  };

  /// Creates the readers (attached to `waitset`). @throws std::invalid_argument for bad names.
  Px4Source(dds::Participant& participant, dds::WaitSet& waitset,
            const ingest::IngestParams& params, const ingest::Px4IngestConfig& config,
            const dds::Px4TopicOptions& topics);

  /// Takes everything pending and hands accepted samples to `sink` in PX4 sample-time order.
  void drain(Sink& sink) noexcept;

  const ingest::Px4Ingest& ingest() const noexcept { return ingest_; }

 private:
  void on_attitude(const msg::px4::VehicleAttitude& in, Sink& sink) noexcept;
  void on_odometry(const msg::px4::VehicleOdometry& in, Sink& sink) noexcept;

  ingest::Px4Ingest ingest_;
  dds::Reader<msg::px4::VehicleAttitude> attitude_;
  dds::Reader<msg::px4::VehicleAngularVelocity> rate_;
  dds::Reader<msg::px4::VehicleOdometry> odometry_;
  /// One wake-up's samples (the readers' depth, deploy/dds px4_out), preallocated.
  static constexpr std::size_t kPending = 10;
  std::array<msg::px4::VehicleAttitude, kPending> att_{};
  std::array<msg::px4::VehicleOdometry, kPending> odo_{};
};

}  // namespace pendant::imu_ingest
