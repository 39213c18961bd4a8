#include "estimator_node.hpp"

#include <chrono>

#include "pendant/estimation/ekf_config.hpp"
#include "pendant/estimation/estimator_wire.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"

namespace pendant::estimator {

using estimation::EstimatorHealth;

void EstimatorNode::configure_node(const config::ConfigNode& root) {
  const model::PendulumModel model(model::load_pendulum_params(root.child("model")));
  core_.emplace(model, estimation::load_ekf_params(root.child("estimator")));
  measurement_ = participant().create_reader<msg::Measurement>("stream");
  thrusts_ = participant().create_reader<msg::MotorThrusts>("stream");
  estimate_ = participant().create_writer<msg::JointStateEstimate>("stream");
  if (!fed_by_chain()) {  // chained: imu_ingest's thread runs process_pending (service_node.hpp)
    waitset().attach(measurement_);
    waitset().attach(thrusts_);
  }
  const auto& c = core_->ekf().counters();
  const auto& k = core_->counters();
  auto& h = health();
  h.add_counter("measurements", &k.measurements);
  h.add_counter("published", &published_);
  h.add_counter("orientation_upd", &c.orientation_updates);
  h.add_counter("velocity_upd", &c.velocity_updates);
  h.add_counter("gated", &k.gated);
  h.add_counter("rejected", &k.rejected);
  h.add_counter("non_finite", &c.rejected_non_finite);
  h.add_counter("out_of_order", &c.out_of_order);
  h.add_counter("resets", &k.resets);
  h.add_counter("numerical_faults", &c.numerical_faults);
  h.add_counter("missed_updates", &k.missed_updates);
}

void EstimatorNode::spin_once(dds::WaitSet& waitset) {
  waitset.wait(std::chrono::milliseconds(20));
}

void EstimatorNode::process_pending() {
  msg::MotorThrusts t;
  while (thrusts_.take(t)) core_->on_input(t.header.timestamp, estimation::achieved_wrench(t));
  msg::Measurement m;
  while (measurement_.take(m)) {
    on_measurement(m);
    health().tick(rt::monotonic_ns());
  }
  switch (core_->health(rt::monotonic_ns())) {
    case EstimatorHealth::kNotInitialised:
      health().set_error("not initialised: waiting for an orientation sample");
      break;
    case EstimatorHealth::kNoMeasurement:
      health().set_error("no measurement: estimate not updated");
      break;
    case EstimatorHealth::kVelocityMissing:
      health().set_error("velocity missing: q4, q5 and rates rely on orientation only");
      break;
    case EstimatorHealth::kOk:
      health().set_degraded(false);
      break;
  }
}

void EstimatorNode::on_measurement(const msg::Measurement& m) noexcept {
  if (!core_->on_measurement(estimation::from_wire(m), rt::monotonic_ns())) return;
  if (state() != rt::LifecycleState::kActive) return;
  msg::JointStateEstimate e{};
  e.header = service::derived_header(m.header, seq_++);
  estimation::to_wire(core_->estimate(), &e);
  e.header.timestamp = rt::monotonic_ns();
  if (estimate_.write(e)) ++published_;
}

}  // namespace pendant::estimator
