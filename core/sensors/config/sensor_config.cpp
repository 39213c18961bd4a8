#include "pendant/sensors/sensor_config.hpp"

namespace pendant::sensors {

SensorParams load_sensor_params(const config::ConfigNode& node) {
  node.check_keys({"orientation_rate_hz", "velocity_rate_hz", "angular_rate_rate_hz",
                   "orientation_noise_rad", "velocity_noise_mps", "angular_rate_noise_radps",
                   "jitter_s", "dropout_probability"});
  SensorParams p;
  p.orientation_rate_hz = node.get_non_negative("orientation_rate_hz", p.orientation_rate_hz);
  p.velocity_rate_hz = node.get_non_negative("velocity_rate_hz", p.velocity_rate_hz);
  p.angular_rate_rate_hz = node.get_non_negative("angular_rate_rate_hz", p.angular_rate_rate_hz);
  p.orientation_noise_rad = node.get_non_negative("orientation_noise_rad", p.orientation_noise_rad);
  p.velocity_noise_mps = node.get_non_negative("velocity_noise_mps", p.velocity_noise_mps);
  p.angular_rate_noise_radps =
      node.get_non_negative("angular_rate_noise_radps", p.angular_rate_noise_radps);
  p.jitter_s = node.get_non_negative("jitter_s", p.jitter_s);
  p.dropout_probability = node.get_checked(
      "dropout_probability", p.dropout_probability, [](double v) { return v >= 0.0 && v < 1.0; },
      "must be in [0, 1)");
  if (const std::string error = validate(p); !error.empty()) {
    throw config::ConfigError(node.source() + ": " +
                              (node.path().empty() ? "" : node.path() + ".") + error);
  }
  return p;
}

}  // namespace pendant::sensors
