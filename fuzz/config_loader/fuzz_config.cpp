// libFuzzer target for the configuration loaders: the input is a YAML file's text. It is parsed by
// config::ConfigNode and handed to every section loader of the stack (the same calls the services
// make while configuring). Properties checked besides "no crash / no UB / no hang":
//   - the only exception that escapes is config::ConfigError, and its message starts with the file
//     name (so every error a user sees names the file);
//   - parameters a loader returns pass their own validation (a loader never hands out values the
//     library would refuse later, when the process is already running).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "pendant/actuation/esc_output_config.hpp"
#include "pendant/config/config_node.hpp"
#include "pendant/control/control_config.hpp"
#include "pendant/estimation/ekf_config.hpp"
#include "pendant/ingest/ingest_config.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/rt/realtime.hpp"
#include "pendant/sensors/sensor_config.hpp"

namespace {

constexpr std::string_view kSource = "fuzz.yaml";

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename F>
void expect_only_config_errors(F&& load) {
  try {
    load();
  } catch (const pendant::config::ConfigError& e) {
    check(std::string_view(e.what()).substr(0, kSource.size()) == kSource);
  }
  // Anything else propagates: libFuzzer reports the uncaught exception as a crash.
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cfg = pendant::config;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<cfg::ConfigNode> root;
  expect_only_config_errors(
      [&] { root.emplace(cfg::ConfigNode::parse(text, std::string(kSource))); });
  if (!root) return 0;
  expect_only_config_errors(
      [&] { (void)pendant::model::load_pendulum_params(root->child("model")); });
  expect_only_config_errors(
      [&] { (void)pendant::control::load_control_params(root->child("control")); });
  expect_only_config_errors(
      [&] { (void)pendant::estimation::load_ekf_params(root->child("estimator")); });
  expect_only_config_errors(
      [&] { (void)pendant::sensors::load_sensor_params(root->child("sensors")); });
  expect_only_config_errors([&] {
    const auto p = pendant::ingest::load_ingest_params(root->child("ingest"));
    check(pendant::ingest::validate(p).empty());
  });
  expect_only_config_errors([&] {
    const auto p = pendant::actuation::load_esc_output_params(root->child("esc_output"));
    check(pendant::actuation::validate(p).empty());
  });
  expect_only_config_errors([&] {
    const auto services = root->child("services");
    for (const char* s : {"imu_ingest", "estimator", "controller", "esc_output", "plant_sim"}) {
      (void)pendant::rt::load_realtime_config(services.child(s).child("realtime"));
    }
  });
  return 0;
}
