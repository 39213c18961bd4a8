#include "pendant/sensors/sensor_simulator.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pendant::sensors {
namespace {

std::string problem(const char* field, double value, const char* reason) {
  return std::string(field) + ": " + std::to_string(value) + ": " + reason;
}

}  // namespace

std::string validate(const SensorParams& p) {
  struct Rate {
    const char* name;
    double value;
  };
  for (const Rate& r : {Rate{"orientation_rate_hz", p.orientation_rate_hz},
                        Rate{"velocity_rate_hz", p.velocity_rate_hz},
                        Rate{"angular_rate_rate_hz", p.angular_rate_rate_hz}}) {
    if (!std::isfinite(r.value) || r.value < 0.0) return problem(r.name, r.value, "must be >= 0");
    if (r.value > 0.0 && p.jitter_s * r.value >= 1.0) {
      return problem("jitter_s", p.jitter_s, "must be smaller than every sensor period");
    }
  }
  for (const Rate& r : {Rate{"orientation_noise_rad", p.orientation_noise_rad},
                        Rate{"velocity_noise_mps", p.velocity_noise_mps},
                        Rate{"angular_rate_noise_radps", p.angular_rate_noise_radps},
                        Rate{"jitter_s", p.jitter_s}}) {
    if (!std::isfinite(r.value) || r.value < 0.0) return problem(r.name, r.value, "must be >= 0");
  }
  if (!std::isfinite(p.dropout_probability) || p.dropout_probability < 0.0 ||
      p.dropout_probability >= 1.0) {
    return problem("dropout_probability", p.dropout_probability, "must be in [0, 1)");
  }
  return {};
}

SensorSimulator::SensorSimulator(const model::PendulumModel& model, const SensorParams& params,
                                 std::uint64_t seed)
    : model_(model), params_(params), rng_(seed) {
  if (const std::string error = validate(params); !error.empty()) {
    throw std::invalid_argument("sensor parameters: " + error);
  }
  const std::array<double, kNumSensors> rates{params.orientation_rate_hz, params.velocity_rate_hz,
                                              params.angular_rate_rate_hz};
  for (std::size_t s = 0; s < kNumSensors; ++s) {
    enabled_[s] = rates[s] > 0.0;
    period_s_[s] = rates[s] > 0.0 ? 1.0 / rates[s] : std::numeric_limits<double>::infinity();
    next_index_[s] = 0;
    next_time_s_[s] = draw_jitter();
  }
}

double SensorSimulator::draw_jitter() noexcept {
  return params_.jitter_s * uniform_(rng_);
}

bool SensorSimulator::due(std::size_t s, double t_s) noexcept {
  if (!enabled_[s] || t_s < next_time_s_[s]) return false;
  // Samples overtaken by a later one before this call are lost (the caller looked too late).
  bool first = true;
  while (t_s >= next_time_s_[s]) {
    if (!first) ++counters_.missed[s];
    first = false;
    ++next_index_[s];
    next_time_s_[s] = static_cast<double>(next_index_[s]) * period_s_[s] + draw_jitter();
  }
  if (params_.dropout_probability > 0.0 && uniform_(rng_) < params_.dropout_probability) {
    ++counters_.dropped[s];
    return false;
  }
  ++counters_.published[s];
  return true;
}

SensorOutput SensorSimulator::sample(double t_s, const Vector10d& x_true) noexcept {
  SensorOutput out;
  last_call_s_ = t_s;
  if (due(index(Sensor::kOrientation), t_s)) {
    const Vector3d noise(normal_(rng_), normal_(rng_), normal_(rng_));
    // Body-frame perturbation, the same model the EKF's residual assumes.
    const Eigen::Matrix3d measured = attitude<double>(model_, Vector5d(x_true.head<5>())) *
                                     rotation_exp(params_.orientation_noise_rad * noise);
    out.orientation = OrientationSample{t_s, canonical_quaternion(measured)};
  }
  if (due(index(Sensor::kVelocity), t_s)) {
    const Vector3d noise(normal_(rng_), normal_(rng_), normal_(rng_));
    out.velocity = VelocitySample{
        t_s, velocity_world<double>(model_, x_true) + params_.velocity_noise_mps * noise};
  }
  if (due(index(Sensor::kAngularRate), t_s)) {
    const Vector3d noise(normal_(rng_), normal_(rng_), normal_(rng_));
    out.angular_rate = AngularRateSample{
        t_s, angular_rate_body<double>(model_, x_true) + params_.angular_rate_noise_radps * noise};
  }
  return out;
}

double SensorSimulator::next_sample_time_s() const noexcept {
  double next = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < kNumSensors; ++s) {
    if (enabled_[s] && next_time_s_[s] < next) next = next_time_s_[s];
  }
  return next;
}

void SensorSimulator::set_enabled(Sensor sensor, bool enabled) noexcept {
  const std::size_t s = index(sensor);
  if (!std::isfinite(period_s_[s])) return;  // rate 0: never published
  if (enabled && !enabled_[s]) {
    // Resume on the grid after the latest call: the silent period is not "missed".
    next_index_[s] = static_cast<std::int64_t>(std::floor(last_call_s_ / period_s_[s])) + 1;
    next_time_s_[s] = static_cast<double>(next_index_[s]) * period_s_[s] + draw_jitter();
  }
  enabled_[s] = enabled;
}

}  // namespace pendant::sensors
