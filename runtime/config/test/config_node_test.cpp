#include "pendant/config/config_node.hpp"

#include <gtest/gtest.h>

namespace pendant::config {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ConfigNode, ReadsValuesAndFallsBackToDefaults) {
  const auto root = ConfigNode::parse("platform:\n  mass_kg: 4.06\n", "model.yaml");
  EXPECT_DOUBLE_EQ(root.child("platform").get_positive("mass_kg", 1.0), 4.06);
  EXPECT_DOUBLE_EQ(root.child("platform").get_positive("arm_m", 0.4), 0.4);
  EXPECT_DOUBLE_EQ(root.child("absent").get<double>("x", 2.5), 2.5);
}

TEST(ConfigNode, ErrorNamesFileFieldAndValue) {
  const auto root = ConfigNode::parse("platform:\n  mass_kg: -4.06\n", "model.yaml");
  EXPECT_EQ(error_of([&] { root.child("platform").get_positive("mass_kg", 1.0); }),
            "model.yaml: platform.mass_kg: -4.06: must be > 0");
}

TEST(ConfigNode, RejectsUnknownKeys) {
  const auto root = ConfigNode::parse("platform:\n  mass: 4.06\n", "model.yaml");
  const auto msg = error_of([&] { root.child("platform").check_keys({"mass_kg", "arm_m"}); });
  EXPECT_NE(msg.find("model.yaml: platform.mass: 4.06: unknown key"), std::string::npos) << msg;
}

TEST(ConfigNode, RejectsKeysThatAreNotPlainNames) {
  // YAML allows a sequence or an aliased mapping as a key; found by fuzz/config_loader, where the
  // conversion escaped as a yaml-cpp exception instead of a ConfigError.
  const auto root = ConfigNode::parse("lqr: {[1, 2]: 3}\n", "c.yaml");
  EXPECT_EQ(error_of([&] { root.child("lqr").check_keys({"q_diag"}); }),
            "c.yaml: lqr: [1, 2]: a key must be a plain name");
}

TEST(ConfigNode, RejectsWrongTypesAndLengths) {
  const auto root = ConfigNode::parse("a: hello\nv: [1, 2]\nn: [1, x]\n", "c.yaml");
  EXPECT_EQ(error_of([&] { root.get<double>("a", 0.0); }), "c.yaml: a: hello: must be a number");
  EXPECT_EQ(error_of([&] { root.get_vector("v", {}, 3); }),
            "c.yaml: v: [1, 2]: must have 3 entries, has 2");
  EXPECT_EQ(error_of([&] { root.get_vector("n", {}); }),
            "c.yaml: n: [1, x]: must be a list of numbers");
  EXPECT_EQ(error_of([&] {
              root.get_choice("a", "od", {"od", "pt", "ma"});
            }),
            "c.yaml: a: hello: must be one of: od, pt, ma");
}

TEST(ConfigNode, RejectsNonFiniteAndSyntaxErrors) {
  const auto root = ConfigNode::parse("x: .nan\n", "c.yaml");
  EXPECT_EQ(error_of([&] { root.get_positive("x", 1.0); }), "c.yaml: x: .nan: must be > 0");
  const auto msg = error_of([] { ConfigNode::parse("a: [1, 2\n", "bad.yaml"); });
  EXPECT_EQ(msg.rfind("bad.yaml: line ", 0), 0u) << msg;
  EXPECT_EQ(error_of([] { ConfigNode::load_file("/nonexistent/pendant.yaml"); }),
            "/nonexistent/pendant.yaml: cannot open the configuration file");
}

}  // namespace
}  // namespace pendant::config
