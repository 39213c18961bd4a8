// esc_output --output px4: the rotor thrusts as PX4 offboard direct-actuator commands, through the
// Micro XRCE-DDS Agent (idl/px4, QoS profile px4_in: PX4's readers are best effort, volatile).
//
//   rt/[<ns>/]fmu/in/offboard_control_mode  OffboardControlMode with direct_actuator, at
//                                            heartbeat_hz (>= 2 Hz: PX4 leaves offboard without
//                                            it) from configuration on, before and while offboard
//   rt/[<ns>/]fmu/in/actuator_motors         ActuatorMotors for every output esc_output sends:
//                                            control[i] = normalised throttle sqrt(F_i / F_max)
//                                            (core/motor, F_max 9 N) when following a command;
//                                            NaN for every motor (PX4: stop) when disarmed, after
//                                            the watchdog, with a stale source or in failsafe;
//                                            motors beyond the platform's rotors always NaN
// Timestamps are microseconds of CLOCK_REALTIME: with UXRCE_DDS_SYNCT=1 PX4 takes inbound times
// on the agent's clock, the system clock (deploy/px4/README.md). timestamp_sample is the PX4
// timestamp_sample of the attitude sample the command answers: imu_ingest --fc px4 makes it the
// sensor sample's seq, which every derived sample carries as source_seq (px4_source.hpp).
// Arming and the watchdog are EscOutputLogic's, exactly as for DroneCAN.
#pragma once

#include <cstdint>

#include "output_sink.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/dds/px4_topic.hpp"
#include "pendant/msg/px4_msgs.hpp"

namespace pendant::esc_output {

struct Px4OutputParams {
  double heartbeat_hz = 10.0;  ///< OffboardControlMode rate; must be >= 2 (PX4's requirement)
  double max_thrust_n = 9.0;   ///< thrust at control = 1 (the platform geometry's rotor limit)
};

class Px4Output final : public OutputSink {
 public:
  /// @throws std::invalid_argument for a heartbeat below 2 Hz or bad topic names.
  Px4Output(dds::Participant& participant, const dds::Px4TopicOptions& topics,
            const Px4OutputParams& params);

  bool send(const actuation::EscOutput& out, const msg::SampleHeader* command,
            std::uint64_t now_ns) noexcept override;
  void poll(std::uint64_t now_ns) noexcept override;

  std::uint64_t heartbeats() const noexcept { return heartbeats_; }

 private:
  Px4OutputParams params_;
  std::uint64_t heartbeat_period_ns_;
  std::uint64_t last_heartbeat_ns_ = 0;
  std::uint64_t heartbeats_ = 0;
  dds::Writer<msg::px4::ActuatorMotors> motors_;
  dds::Writer<msg::px4::OffboardControlMode> mode_;
};

/// Microseconds of CLOCK_REALTIME (the agent's clock with UXRCE_DDS_SYNCT=1).
std::uint64_t realtime_us() noexcept;

}  // namespace pendant::esc_output
