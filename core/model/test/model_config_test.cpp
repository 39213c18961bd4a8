#include "pendant/model/model_config.hpp"

#include <gtest/gtest.h>

namespace pendant::model {
namespace {

using config::ConfigError;
using config::ConfigNode;

std::string error_of(const std::string& yaml) {
  try {
    (void)load_pendulum_params(ConfigNode::parse(yaml, "model.yaml").child("model"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ModelConfig, DefaultsAndOverrides) {
  const PendulumParams p =
      load_pendulum_params(ConfigNode::parse("model: {mass_kg: 5.0}\n", "m.yaml").child("model"));
  EXPECT_EQ(p.mass_kg, 5.0);
  EXPECT_EQ(p.link1_m, 0.75);
  EXPECT_EQ(p.inertia_kgm2, Vector3d(0.0646, 0.0646, 0.0682));
}

TEST(ModelConfig, ErrorsNameFileFieldAndValue) {
  const std::string mass = error_of("model:\n  mass_kg: -4.06\n");
  EXPECT_NE(mass.find("model.yaml"), std::string::npos) << mass;
  EXPECT_NE(mass.find("mass_kg"), std::string::npos) << mass;
  EXPECT_NE(mass.find("-4.06"), std::string::npos) << mass;
  const std::string inertia = error_of("model:\n  inertia_kgm2: [0.01, 0.01, 0.5]\n");
  EXPECT_NE(inertia.find("model.yaml"), std::string::npos) << inertia;
  EXPECT_NE(inertia.find("inertia_kgm2"), std::string::npos) << inertia;
  EXPECT_NE(inertia.find("0.5"), std::string::npos) << inertia;
  const std::string unknown = error_of("model:\n  masss: 4\n");
  EXPECT_NE(unknown.find("masss"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace pendant::model
