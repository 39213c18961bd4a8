#include "pendant/control/control_config.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace pendant::control {
namespace {

template <int N>
Eigen::Matrix<double, N, 1> read_vector(const config::ConfigNode& node, std::string_view key,
                                        const Eigen::Matrix<double, N, 1>& fallback,
                                        bool allow_zero) {
  const std::vector<double> fb(fallback.data(), fallback.data() + N);
  const std::vector<double> v = node.get_vector(key, fb, N);
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    if (v[static_cast<std::size_t>(i)] < 0.0 ||
        (!allow_zero && v[static_cast<std::size_t>(i)] == 0.0)) {
      std::ostringstream value;
      value << v[static_cast<std::size_t>(i)];
      node.fail(key, value.str(),
                "entry " + std::to_string(i) + (allow_zero ? " must be >= 0" : " must be > 0"));
    }
    out(i) = v[static_cast<std::size_t>(i)];
  }
  return out;
}

std::string preset_list(const std::vector<std::string_view>& names) {
  std::string out;
  for (const auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

constexpr std::array<model::PlatformKind, 3> kPlatforms{model::PlatformKind::kOmnidirectional,
                                                        model::PlatformKind::kPlanarThrust,
                                                        model::PlatformKind::kMinimalActuated};

// The keys of one law's section, applied on top of `p` (a preset replaces p first).
void apply_lqr(const config::ConfigNode& node, model::PlatformKind platform, LqrParams& p) {
  if (node.has("preset")) {
    const std::string preset = node.require<std::string>("preset");
    const auto found = lqr_preset(preset, platform);
    if (!found)
      node.fail("preset", preset,
                "unknown preset (valid: " + preset_list(lqr_preset_names()) + ")");
    p = *found;
  }
  p.q_diag = read_vector<10>(node, "q_diag", p.q_diag, true);
  p.r_diag = read_vector<6>(node, "r_diag", p.r_diag, false);
}

LqrParams load_lqr(const config::ConfigNode& node, model::PlatformKind platform) {
  node.check_keys({"preset", "q_diag", "r_diag", "od", "pt", "ma"});
  LqrParams p;
  apply_lqr(node, platform, p);
  const std::string name(model::to_string(platform));
  if (node.has(name)) {
    const auto sub = node.child(name);
    sub.check_keys({"preset", "q_diag", "r_diag"});
    apply_lqr(sub, platform, p);
  }
  return p;
}

void apply_pdplus(const config::ConfigNode& node, model::PlatformKind platform, PdPlusParams& p) {
  if (node.has("preset")) {
    const std::string preset = node.require<std::string>("preset");
    const auto found = pdplus_preset(preset, platform);
    if (!found)
      node.fail("preset", preset,
                "unknown preset (valid: " + preset_list(pdplus_preset_names()) + ")");
    p = *found;
  }
  p.kp_od = read_vector<5>(node, "kp_od", p.kp_od, false);
  // Kd defaults to critical damping of a unit-inertia axis, 2 sqrt(Kp), when only Kp is given.
  p.kd_od = read_vector<5>(node, "kd_od",
                           node.has("kp_od") ? model::Vector5d(2.0 * p.kp_od.cwiseSqrt()) : p.kd_od,
                           true);
  p.kp_underactuated = read_vector<3>(node, "kp_underactuated", p.kp_underactuated, false);
  p.kd_underactuated = read_vector<3>(node, "kd_underactuated",
                                      node.has("kp_underactuated")
                                          ? Eigen::Vector3d(2.0 * p.kp_underactuated.cwiseSqrt())
                                          : p.kd_underactuated,
                                      true);
  // Row-major [row Fx: v_n1, v_n2; row Fy; row Mz]; signed.
  const std::vector<double> kn_fb{p.kn_underactuated(0, 0), p.kn_underactuated(0, 1),
                                  p.kn_underactuated(1, 0), p.kn_underactuated(1, 1),
                                  p.kn_underactuated(2, 0), p.kn_underactuated(2, 1)};
  const std::vector<double> kn = node.get_vector("kn_underactuated", kn_fb, 6);
  for (int i = 0; i < 6; ++i) p.kn_underactuated(i / 2, i % 2) = kn[static_cast<std::size_t>(i)];
  const std::vector<double> sp = node.get_vector(
      "setpoint_od", std::vector<double>(p.setpoint_od.data(), p.setpoint_od.data() + 5), 5);
  for (int i = 0; i < 5; ++i) p.setpoint_od(i) = sp[static_cast<std::size_t>(i)];
  p.latch_setpoint_on_reset = node.get<bool>("latch_setpoint_on_reset", p.latch_setpoint_on_reset);
}

std::vector<std::string> pdplus_keys() {
  return {"preset",
          "kp_od",
          "kd_od",
          "kp_underactuated",
          "kd_underactuated",
          "kn_underactuated",
          "setpoint_od",
          "latch_setpoint_on_reset"};
}

PdPlusParams load_pdplus(const config::ConfigNode& node, model::PlatformKind platform) {
  std::vector<std::string> keys = pdplus_keys();
  keys.insert(keys.end(), {"od", "pt", "ma"});
  node.check_keys(keys);
  PdPlusParams p;
  apply_pdplus(node, platform, p);
  const std::string name(model::to_string(platform));
  if (node.has(name)) {
    const auto sub = node.child(name);
    sub.check_keys(pdplus_keys());
    apply_pdplus(sub, platform, p);
  }
  return p;
}

}  // namespace

ControlParams load_control_params(const config::ConfigNode& node) {
  node.check_keys({"lqr", "pdplus"});
  ControlParams p;
  for (const auto k : kPlatforms) {
    p.lqr_by_platform[static_cast<std::size_t>(k)] = load_lqr(node.child("lqr"), k);
    p.pdplus_by_platform[static_cast<std::size_t>(k)] = load_pdplus(node.child("pdplus"), k);
  }
  // The base values (for code that reads params.lqr / params.pdplus directly): pt's.
  p.lqr = *p.lqr_by_platform[static_cast<std::size_t>(model::PlatformKind::kPlanarThrust)];
  p.pdplus = *p.pdplus_by_platform[static_cast<std::size_t>(model::PlatformKind::kPlanarThrust)];
  return p;
}

}  // namespace pendant::control
