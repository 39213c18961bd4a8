// estimator: the validated measurement in, the joint-state estimate out (core/estimation's EKF).
//
// Driven by the measurement topic: each measurement is applied at its own sample time (orientation
// and velocity each when their availability flag is set), after predicting with the wrench the
// motors actually produced (esc_output's achieved wrench, held between its samples). The first
// orientation sample initialises the filter; a gap longer than the EKF's max_prediction_s resets it
// and the next orientation starts it again.
//
// Triggering rule (one command per control period): the attitude sample is the control clock. An
// estimate is published for every measurement that carries an orientation sample the filter
// reached (applied, or gated by the NIS test: the state is then the prediction to that sample
// time), and for no other: a measurement of a slower sensor alone (velocity, 100 Hz) is fused at
// its own sample time and publishes nothing; its information reaches the controller with the next
// attitude sample's estimate. So each attitude sample yields exactly one estimate, one command
// and one CAN transfer, and a sample without one downstream is a real loss. The header carries the
// measurement's sensor provenance (the attitude sample's seq and time).
// The health report is degraded while the filter is not initialised or a sensor is missing.
#pragma once

#include <optional>

#include "pendant/estimation/ekf.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"

namespace pendant::estimator {

class EstimatorNode final : public service::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void spin_once(dds::WaitSet& waitset) override;

 protected:
  void configure_node(const config::ConfigNode& root) override;

 private:
  void on_measurement(const msg::Measurement& m) noexcept;
  void publish(const msg::Measurement& m) noexcept;
  double to_filter_time(std::uint64_t t_ns) const noexcept;

  std::optional<model::PendulumModel> model_;
  std::optional<estimation::Ekf> ekf_;
  dds::Reader<msg::Measurement> measurement_;
  dds::Reader<msg::MotorThrusts> thrusts_;
  dds::Writer<msg::JointStateEstimate> estimate_;
  std::uint64_t epoch_ns_ = 0;  ///< filter time 0 (the first measurement's sample time)
  std::uint64_t seq_ = 0;
  std::uint64_t last_measurement_ns_ = 0;
  std::uint64_t last_velocity_ns_ = 0;

  std::uint64_t measurements_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t resets_ = 0;
  std::uint64_t rejected_ = 0;  ///< updates the EKF refused (non-finite, out of order, time jump)
  std::uint64_t gated_ = 0;
  std::uint64_t missed_updates_ = 0;
};

}  // namespace pendant::estimator
