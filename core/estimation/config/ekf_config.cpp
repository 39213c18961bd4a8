#include "pendant/estimation/ekf_config.hpp"

namespace pendant::estimation {

EkfParams load_ekf_params(const config::ConfigNode& node) {
  node.check_keys({"orientation_noise_rad", "velocity_noise_mps", "angular_rate_noise_radps",
                   "use_angular_rate", "process_noise_q", "process_noise_qdot",
                   "initial_std_q123_rad", "initial_std_q45_rad", "initial_std_qdot_radps",
                   "nis_gate", "max_consecutive_gated", "max_step_s", "max_prediction_s"});
  EkfParams p;
  p.orientation_noise_rad = node.get_positive("orientation_noise_rad", p.orientation_noise_rad);
  p.velocity_noise_mps = node.get_positive("velocity_noise_mps", p.velocity_noise_mps);
  p.angular_rate_noise_radps =
      node.get_positive("angular_rate_noise_radps", p.angular_rate_noise_radps);
  p.use_angular_rate = node.get<bool>("use_angular_rate", p.use_angular_rate);
  p.process_noise_q = node.get_non_negative("process_noise_q", p.process_noise_q);
  p.process_noise_qdot = node.get_non_negative("process_noise_qdot", p.process_noise_qdot);
  p.initial_std_q123_rad = node.get_positive("initial_std_q123_rad", p.initial_std_q123_rad);
  p.initial_std_q45_rad = node.get_positive("initial_std_q45_rad", p.initial_std_q45_rad);
  p.initial_std_qdot_radps = node.get_positive("initial_std_qdot_radps", p.initial_std_qdot_radps);
  p.nis_gate = node.get_positive("nis_gate", p.nis_gate);
  p.max_consecutive_gated = node.get<int>("max_consecutive_gated", p.max_consecutive_gated);
  if (p.max_consecutive_gated < 1) node.fail_at("max_consecutive_gated", "must be >= 1");
  p.max_step_s = node.get_positive("max_step_s", p.max_step_s);
  p.max_prediction_s = node.get_positive("max_prediction_s", p.max_prediction_s);
  if (const std::string error = validate(p); !error.empty()) {
    // validate() reports "field: value: reason"; prefix file and section.
    throw config::ConfigError(node.source() + ": " +
                              (node.path().empty() ? "" : node.path() + ".") + error);
  }
  return p;
}

}  // namespace pendant::estimation
