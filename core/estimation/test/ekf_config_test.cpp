// The EKF YAML loader: defaults, overrides, and errors naming file, field and value.
#include <gtest/gtest.h>

#include <string>

#include "pendant/estimation/ekf_config.hpp"

namespace pendant::estimation {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    load_ekf_params(config::ConfigNode::parse(yaml, "ekf.yaml").child("ekf"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(EkfConfig, AbsentKeysKeepDefaultsAndOverridesApply) {
  const EkfParams defaults;
  const EkfParams empty = load_ekf_params(config::ConfigNode::empty("<defaults>"));
  EXPECT_EQ(empty.velocity_noise_mps, defaults.velocity_noise_mps);
  EXPECT_EQ(empty.nis_gate, defaults.nis_gate);
  const EkfParams p = load_ekf_params(
      config::ConfigNode::parse("ekf: {velocity_noise_mps: 0.05, use_angular_rate: true, "
                                "max_consecutive_gated: 10}",
                                "ekf.yaml")
          .child("ekf"));
  EXPECT_EQ(p.velocity_noise_mps, 0.05);
  EXPECT_TRUE(p.use_angular_rate);
  EXPECT_EQ(p.max_consecutive_gated, 10);
  EXPECT_EQ(p.orientation_noise_rad, defaults.orientation_noise_rad);
}

TEST(EkfConfig, ErrorsNameFileFieldAndValue) {
  std::string what = load_error("ekf: {orientation_noise_rad: -0.1}");
  EXPECT_NE(what.find("ekf.yaml"), std::string::npos) << what;
  EXPECT_NE(what.find("ekf.orientation_noise_rad"), std::string::npos) << what;
  EXPECT_NE(what.find("-0.1"), std::string::npos) << what;

  what = load_error("ekf: {process_noise_q: 0, process_noise_qdot: 0}");
  EXPECT_NE(what.find("ekf.process_noise_qdot"), std::string::npos) << what;

  what = load_error("ekf: {max_consecutive_gated: 0}");
  EXPECT_NE(what.find("max_consecutive_gated"), std::string::npos) << what;

  what = load_error("ekf: {max_step_s: 2.0}");  // longer than max_prediction_s (1 s)
  EXPECT_NE(what.find("ekf.max_step_s"), std::string::npos) << what;

  what = load_error("ekf: {velocity_noise: 0.1}");  // unknown key (missing unit suffix)
  EXPECT_NE(what.find("velocity_noise"), std::string::npos) << what;

  what = load_error("ekf: {nis_gate: abc}");
  EXPECT_NE(what.find("nis_gate"), std::string::npos) << what;
}

}  // namespace
}  // namespace pendant::estimation
