// estimator: the validated measurement in, the joint-state estimate out (core/estimation's EKF).
//
// The per-measurement logic (initialisation, update order, the triggering rule, what an estimate
// contains and names) is core/estimation's EstimatorCore (estimator_core.hpp), the same object
// tools/replay runs on a recording. This node only wires it: each motor thrusts sample taken is
// held (esc_output's achieved wrench: the wrench the motors actually produce), each measurement is
// applied with the receive time as `now`, and an estimate due is published with the measurement's
// sensor provenance in its header (the attitude sample's seq and time). All pending thrusts are
// taken before the pending measurements; the estimate names the thrusts sample it held.
// The health report is degraded while the filter is not initialised or a sensor is missing.
#pragma once

#include <optional>

#include "pendant/estimation/estimator_core.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"

namespace pendant::estimator {

class EstimatorNode final : public service::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void spin_once(dds::WaitSet& waitset) override;
  void process_pending() override;

 protected:
  void configure_node(const config::ConfigNode& root) override;

 private:
  void on_measurement(const msg::Measurement& m) noexcept;

  std::optional<estimation::EstimatorCore> core_;
  dds::Reader<msg::Measurement> measurement_;
  dds::Reader<msg::MotorThrusts> thrusts_;
  dds::Writer<msg::JointStateEstimate> estimate_;
  std::uint64_t seq_ = 0;
  std::uint64_t published_ = 0;
};

}  // namespace pendant::estimator
