#include "pendant/estimation/estimator_core.hpp"

namespace pendant::estimation {

void EstimatorCore::on_input(std::uint64_t published_ns, const Vector6d& wrench_b) noexcept {
  if (ekf_.hold_input(wrench_b) != EkfStatus::kOk) {
    ++counters_.non_finite_inputs;
    return;
  }
  held_input_ns_ = published_ns;
}

void EstimatorCore::account(EkfStatus s) noexcept {
  if (s == EkfStatus::kOk) return;
  if (s == EkfStatus::kGated) {
    ++counters_.gated;
  } else if (s == EkfStatus::kTimeJump) {
    // A long gap (sensor restart): start again from the next orientation sample.
    ekf_.reset();
    held_input_ns_ = 0;  // the EKF holds a zero wrench again
    ++counters_.resets;
  } else {
    ++counters_.rejected;
  }
}

bool EstimatorCore::on_measurement(const MeasurementSample& m, std::uint64_t now_ns) noexcept {
  ++counters_.measurements;
  last_measurement_ns_ = now_ns;
  if (!ekf_.initialized()) {
    if (!m.orientation_available) return false;
    if (ekf_.initialize_from_orientation(filter_time_s(m.orientation_t_ns), m.q_wb) !=
        EkfStatus::kOk) {
      ++counters_.rejected;
      return false;
    }
    ++updates_;
    held_input_ns_ = 0;  // initialisation holds a zero wrench until the next input
    clear_velocities();
    return emit(now_ns);
  }
  bool reached_orientation = false;
  if (m.orientation_available) {
    const EkfStatus s = ekf_.update_orientation(filter_time_s(m.orientation_t_ns), m.q_wb);
    reached_orientation = s == EkfStatus::kOk || s == EkfStatus::kGated;
    if (reached_orientation) ++updates_;
    account(s);
  }
  if (m.velocity_available && ekf_.initialized()) {
    last_velocity_ns_ = now_ns;
    const EkfStatus s = ekf_.update_velocity(filter_time_s(m.velocity_t_ns), m.v_w);
    if (s == EkfStatus::kOk || s == EkfStatus::kGated) {
      ++updates_;
      // Keep the last kNamedVelocities, oldest first.
      std::size_t i = velocity_count_;
      if (i >= kNamedVelocities) {
        for (std::size_t k = 1; k < kNamedVelocities; ++k) {
          velocity_t_ns_[k - 1] = velocity_t_ns_[k];
          velocity_input_ns_[k - 1] = velocity_input_ns_[k];
        }
        i = kNamedVelocities - 1;
      }
      velocity_t_ns_[i] = m.velocity_t_ns;
      velocity_input_ns_[i] = held_input_ns_;
      ++velocity_count_;
    }
    account(s);
  }
  if (!m.orientation_available && !m.velocity_available) ++counters_.missed_updates;
  return reached_orientation && ekf_.initialized() && emit(now_ns);
}

bool EstimatorCore::emit(std::uint64_t now_ns) noexcept {
  const Vector10d& x = ekf_.state();
  if (!x.allFinite()) return false;  // never output a non-finite estimate
  out_.x = x;
  out_.p = ekf_.covariance();
  out_.healthy = now_ns - last_velocity_ns_ <= kVelocityMissingNs;
  out_.diverged = false;
  out_.missed_updates = static_cast<std::uint32_t>(counters_.missed_updates);
  out_.nis = ekf_.last_orientation_innovation().nis;
  out_.input_ns = held_input_ns_;
  out_.velocity_count = velocity_count_;
  out_.velocity_t_ns = velocity_t_ns_;
  out_.velocity_input_ns = velocity_input_ns_;
  out_.updates = updates_;
  clear_velocities();  // the next estimate names its own
  ++counters_.estimates;
  return true;
}

void EstimatorCore::clear_velocities() noexcept {
  velocity_count_ = 0;
  velocity_t_ns_.fill(0);
  velocity_input_ns_.fill(0);
}

EkfStatus EstimatorCore::seed(std::uint64_t t_ns, const EstimateOutput& e) noexcept {
  const EkfStatus s = ekf_.initialize(filter_time_s(t_ns), e.x, e.p);
  if (s != EkfStatus::kOk) return s;
  held_input_ns_ = 0;  // as initialisation: a zero wrench until the next on_input
  updates_ = e.updates;
  clear_velocities();
  counters_.missed_updates = e.missed_updates;
  out_ = e;
  return s;
}

EstimatorHealth EstimatorCore::health(std::uint64_t now_ns) const noexcept {
  if (!ekf_.initialized()) return EstimatorHealth::kNotInitialised;
  if (now_ns - last_measurement_ns_ > kMeasurementMissingNs) return EstimatorHealth::kNoMeasurement;
  if (now_ns - last_velocity_ns_ > kVelocityMissingNs) return EstimatorHealth::kVelocityMissing;
  return EstimatorHealth::kOk;
}

}  // namespace pendant::estimation
