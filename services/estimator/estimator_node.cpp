#include "estimator_node.hpp"

#include <chrono>

#include "pendant/estimation/ekf_config.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"

namespace pendant::estimator {

using estimation::EkfStatus;

namespace {
constexpr std::uint64_t kVelocityMissingNs = 200'000'000;    // 20 periods at 100 Hz
constexpr std::uint64_t kMeasurementMissingNs = 50'000'000;  // 25 periods at 500 Hz
}  // namespace

void EstimatorNode::configure_node(const config::ConfigNode& root) {
  model_.emplace(model::load_pendulum_params(root.child("model")));
  ekf_.emplace(*model_, estimation::load_ekf_params(root.child("estimator")));
  measurement_ = participant().create_reader<msg::Measurement>("stream");
  thrusts_ = participant().create_reader<msg::MotorThrusts>("stream");
  estimate_ = participant().create_writer<msg::JointStateEstimate>("stream");
  waitset().attach(measurement_);
  waitset().attach(thrusts_);
  const auto& c = ekf_->counters();
  auto& h = health();
  h.add_counter("measurements", &measurements_);
  h.add_counter("published", &published_);
  h.add_counter("orientation_upd", &c.orientation_updates);
  h.add_counter("velocity_upd", &c.velocity_updates);
  h.add_counter("gated", &gated_);
  h.add_counter("rejected", &rejected_);
  h.add_counter("non_finite", &c.rejected_non_finite);
  h.add_counter("out_of_order", &c.out_of_order);
  h.add_counter("resets", &resets_);
  h.add_counter("numerical_faults", &c.numerical_faults);
  h.add_counter("missed_updates", &missed_updates_);
}

double EstimatorNode::to_filter_time(std::uint64_t t_ns) const noexcept {
  return static_cast<double>(static_cast<std::int64_t>(t_ns - epoch_ns_)) * 1e-9;
}

void EstimatorNode::spin_once(dds::WaitSet& waitset) {
  waitset.wait(std::chrono::milliseconds(20));
  msg::MotorThrusts t;
  while (thrusts_.take(t)) {
    model::Vector6d u;
    for (int i = 0; i < 6; ++i) u(i) = t.achieved_wrench_b[static_cast<std::size_t>(i)];
    if (u.allFinite()) ekf_->hold_input(u);  // the wrench the rotors produce from now on
  }
  msg::Measurement m;
  while (measurement_.take(m)) {
    on_measurement(m);
    health().tick(rt::monotonic_ns());
  }
  const std::uint64_t now = rt::monotonic_ns();
  if (!ekf_->initialized()) {
    health().set_error("not initialised: waiting for an orientation sample");
  } else if (now - last_measurement_ns_ > kMeasurementMissingNs) {
    health().set_error("no measurement: estimate not updated");
  } else if (now - last_velocity_ns_ > kVelocityMissingNs) {
    health().set_error("velocity missing: q4, q5 and rates rely on orientation only");
  } else {
    health().set_degraded(false);
  }
}

void EstimatorNode::on_measurement(const msg::Measurement& m) noexcept {
  ++measurements_;
  last_measurement_ns_ = rt::monotonic_ns();
  if (!ekf_->initialized()) {
    if (!m.orientation_available) return;
    epoch_ns_ = m.orientation_timestamp_sample;
    const Eigen::Quaterniond q(m.quaternion_wb[0], m.quaternion_wb[1], m.quaternion_wb[2],
                               m.quaternion_wb[3]);
    if (ekf_->initialize_from_orientation(0.0, q) != EkfStatus::kOk) ++rejected_;
    publish(m);
    return;
  }
  // Triggering rule (estimator_node.hpp): publish once per orientation sample the filter reached.
  bool reached_orientation = false;
  auto account = [&](EkfStatus s) {
    if (s == EkfStatus::kOk) {
      // applied
    } else if (s == EkfStatus::kGated) {
      ++gated_;
    } else if (s == EkfStatus::kTimeJump) {
      // A long gap (sensor restart): start again from the next orientation sample.
      ekf_->reset();
      ++resets_;
    } else {
      ++rejected_;
    }
  };
  if (m.orientation_available) {
    const Eigen::Quaterniond q(m.quaternion_wb[0], m.quaternion_wb[1], m.quaternion_wb[2],
                               m.quaternion_wb[3]);
    const EkfStatus s = ekf_->update_orientation(to_filter_time(m.orientation_timestamp_sample), q);
    reached_orientation = s == EkfStatus::kOk || s == EkfStatus::kGated;
    account(s);
  }
  if (m.velocity_available && ekf_->initialized()) {
    last_velocity_ns_ = last_measurement_ns_;
    account(ekf_->update_velocity(to_filter_time(m.velocity_timestamp_sample),
                                  {m.velocity_w[0], m.velocity_w[1], m.velocity_w[2]}));
  }
  if (!m.orientation_available && !m.velocity_available) ++missed_updates_;
  if (reached_orientation && ekf_->initialized()) publish(m);
}

void EstimatorNode::publish(const msg::Measurement& m) noexcept {
  if (state() != rt::LifecycleState::kActive || !ekf_->initialized()) return;
  msg::JointStateEstimate e{};
  e.header = service::derived_header(m.header, seq_++);
  const auto& x = ekf_->state();
  const auto& p = ekf_->covariance();
  for (int i = 0; i < 5; ++i) {
    e.q[static_cast<std::size_t>(i)] = x(i);
    e.qdot[static_cast<std::size_t>(i)] = x(5 + i);
  }
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) e.covariance[static_cast<std::size_t>(r * 10 + c)] = p(r, c);
  }
  const std::uint64_t now = rt::monotonic_ns();
  e.healthy = x.allFinite() && now - last_velocity_ns_ <= kVelocityMissingNs;
  e.diverged = !x.allFinite();
  e.missed_updates = static_cast<std::uint32_t>(missed_updates_);
  e.nis = ekf_->last_orientation_innovation().nis;  // published on orientation samples only
  if (!x.allFinite()) return;                       // never publish a non-finite estimate
  e.header.timestamp = rt::monotonic_ns();
  if (estimate_.write(e)) ++published_;
}

}  // namespace pendant::estimator
