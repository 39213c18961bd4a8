// imu_ingest: the flight controller's sensor topics in, the validated measurement out.
//
// Each attitude (500 Hz) and velocity (100 Hz) sample is converted from the flight controller's
// NED/FRD frames to the model's W/B frames (core/ingest/frames.hpp), validated
// (core/ingest/sensor_validator.hpp) and, when accepted and the node is active, published at once
// as a Measurement whose availability flags (the paper's lambda_i) mark the sensor it carries; the
// estimator applies it at the sample's own time. A rejected sample is counted and changes nothing.
// The health report turns degraded while a sensor is unavailable (stale).
//
// --fc px4 (ingest.source: px4): the input is PX4's topics instead (px4_source.hpp); the
// Measurement out is the same.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "pendant/dds/px4_topic.hpp"
#include "pendant/ingest/sensor_validator.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"
#include "px4_source.hpp"

namespace pendant::imu_ingest {

class ImuIngestNode final : public service::ServiceNode, private Px4Source::Sink {
 public:
  using ServiceNode::ServiceNode;
  void add_options(CLI::App& app) override;
  void spin_once(dds::WaitSet& waitset) override;
  void process_pending() override;

 protected:
  void configure_node(const config::ConfigNode& root) override;

 private:
  void on_attitude(const msg::Attitude& in, std::uint64_t now_ns) noexcept;
  void on_velocity(const msg::Velocity& in, std::uint64_t now_ns) noexcept;
  void publish(msg::Measurement& m) noexcept override;
  void update_health(std::uint64_t now_ns) noexcept;
  const ingest::SensorValidator& active_validator() const noexcept {
    return px4_ ? px4_->ingest().validator() : *validator_;
  }

  std::string fc_cli_;  ///< --fc stack|px4 (overrides ingest.source)
  dds::Px4TopicOptions px4_topics_cli_;
  std::optional<Px4Source> px4_;  ///< --fc px4
  std::uint64_t px4_clock_jumps_ = 0;
  std::uint64_t px4_clock_outliers_ = 0;
  std::uint64_t px4_resets_ = 0;   ///< quat_reset_counter + odometry reset_counter changes
  std::uint64_t px4_refused_ = 0;  ///< unsupported velocity frame, bad angular velocity

  std::optional<ingest::SensorValidator> validator_;
  dds::Reader<msg::Attitude> attitude_;
  dds::Reader<msg::Velocity> velocity_;
  /// Samples taken in one wake-up, before they are merged by sample time (preallocated: no
  /// allocation on the 500 Hz path). At least the sensor readers' history depth (10, deploy/dds),
  /// so one batch holds all a late wake-up finds and the merge by sample time spans it.
  static constexpr std::size_t kPending = 10;
  std::array<msg::Attitude, kPending> pending_att_{};
  std::array<msg::Velocity, kPending> pending_vel_{};
  dds::Writer<msg::Measurement> measurement_;
  std::uint64_t seq_ = 0;

  // Health counters (summed over both sensors where a verdict applies to both).
  std::uint64_t accepted_attitude_ = 0;
  std::uint64_t accepted_velocity_ = 0;
  std::uint64_t rejected_non_finite_ = 0;
  std::uint64_t rejected_out_of_range_ = 0;
  std::uint64_t rejected_not_unit_ = 0;
  std::uint64_t rejected_duplicate_ = 0;
  std::uint64_t rejected_backwards_ = 0;
  std::uint64_t rejected_stale_ = 0;
  std::uint64_t rejected_future_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t publish_failures_ = 0;
  std::uint64_t unavailable_events_ = 0;
  bool attitude_available_ = false;
  bool velocity_available_ = false;
};

}  // namespace pendant::imu_ingest
