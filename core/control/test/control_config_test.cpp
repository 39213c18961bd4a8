#include "pendant/control/control_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace pendant::control {
namespace {

using config::ConfigError;
using config::ConfigNode;

ControlParams load(const std::string& yaml) {
  return load_control_params(ConfigNode::parse(yaml, "control.yaml").child("control"));
}

std::string error_of(const std::string& yaml) {
  try {
    (void)load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ControlConfig, DefaultsAreTheIssueValues) {
  const ControlParams p = load("control: {}\n");
  EXPECT_EQ(p.lqr.q_diag(0), 200.0);
  EXPECT_EQ(p.lqr.q_diag(5), 50.0);
  EXPECT_EQ(p.lqr.q_diag(9), 0.01);
  EXPECT_TRUE(p.lqr.r_diag.isOnes());
  EXPECT_EQ(p.pdplus.kp_od, (Vector5d() << 400, 400, 100, 100, 100).finished());
  EXPECT_EQ(p.pdplus.kd_underactuated, Eigen::Vector3d(40, 40, 20));
  EXPECT_TRUE(validate(p).empty());
}

TEST(ControlConfig, PresetsAndOverrides) {
  const ControlParams p = load(
      "control:\n  lqr:\n    preset: paper_experiment\n    r_diag: [2, 2, 2, 2, 2, 2]\n"
      "  pdplus:\n    preset: paper_experiment\n    kp_od: [100, 100, 25, 25, 25]\n");
  EXPECT_EQ(p.lqr.q_diag(0), 100.0);
  EXPECT_EQ(p.lqr.q_diag(8), 0.0001);
  EXPECT_EQ(p.lqr.r_diag(3), 2.0);
  EXPECT_EQ(p.pdplus.kp_underactuated, Eigen::Vector3d(25, 25, 0.35));
  EXPECT_EQ(p.pdplus.kd_underactuated, Eigen::Vector3d(10, 10, 0.13));
  EXPECT_EQ(p.pdplus.kd_od, (Vector5d() << 20, 20, 10, 10, 10).finished());  // 2 sqrt(kp)
}

TEST(ControlConfig, ErrorsNameFileFieldAndValue) {
  const std::string unknown = error_of("control:\n  lqr:\n    qq: 1\n");
  EXPECT_NE(unknown.find("control.yaml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("qq"), std::string::npos) << unknown;

  const std::string negative =
      error_of("control:\n  pdplus:\n    kp_underactuated: [400, -5, 100]\n");
  EXPECT_NE(negative.find("control.yaml: control.pdplus.kp_underactuated"), std::string::npos)
      << negative;
  EXPECT_NE(negative.find("-5"), std::string::npos) << negative;

  const std::string wrong_len = error_of("control:\n  lqr:\n    q_diag: [1, 2, 3]\n");
  EXPECT_NE(wrong_len.find("control.lqr.q_diag"), std::string::npos) << wrong_len;

  const std::string preset = error_of("control:\n  lqr:\n    preset: fancy\n");
  EXPECT_NE(preset.find("control.lqr.preset: fancy"), std::string::npos) << preset;
}

}  // namespace
}  // namespace pendant::control
