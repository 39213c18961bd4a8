#include "pendant/control/control_config.hpp"

#include <cmath>
#include <sstream>
#include <string>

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

LqrParams load_lqr(const config::ConfigNode& node) {
  node.check_keys({"preset", "q_diag", "r_diag"});
  LqrParams p;
  if (node.has("preset")) {
    const std::string preset = node.require<std::string>("preset");
    const auto found = lqr_preset(preset);
    if (!found) node.fail("preset", preset, "unknown preset (valid: default, paper_experiment)");
    p = *found;
  }
  p.q_diag = read_vector<10>(node, "q_diag", p.q_diag, true);
  p.r_diag = read_vector<6>(node, "r_diag", p.r_diag, false);
  return p;
}

PdPlusParams load_pdplus(const config::ConfigNode& node) {
  node.check_keys({"preset", "kp_od", "kd_od", "kp_underactuated", "kd_underactuated",
                   "setpoint_od", "latch_setpoint_on_reset"});
  PdPlusParams p;
  if (node.has("preset")) {
    const std::string preset = node.require<std::string>("preset");
    const auto found = pdplus_preset(preset);
    if (!found) node.fail("preset", preset, "unknown preset (valid: default, paper_experiment)");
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
  const std::vector<double> sp = node.get_vector(
      "setpoint_od", std::vector<double>(p.setpoint_od.data(), p.setpoint_od.data() + 5), 5);
  for (int i = 0; i < 5; ++i) p.setpoint_od(i) = sp[static_cast<std::size_t>(i)];
  p.latch_setpoint_on_reset = node.get<bool>("latch_setpoint_on_reset", p.latch_setpoint_on_reset);
  return p;
}

}  // namespace

ControlParams load_control_params(const config::ConfigNode& node) {
  node.check_keys({"lqr", "pdplus"});
  ControlParams p;
  p.lqr = load_lqr(node.child("lqr"));
  p.pdplus = load_pdplus(node.child("pdplus"));
  return p;
}

}  // namespace pendant::control
