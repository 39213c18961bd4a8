#include "pendant/control/controller.hpp"

#include "pendant/control/lqr.hpp"
#include "pendant/control/pdplus.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pendant::control {
namespace {

template <typename V>
std::string check_vector(const char* field, const V& v, bool allow_zero) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = v(i);
    if (!std::isfinite(x) || x < 0.0 || (!allow_zero && x == 0.0)) {
      std::ostringstream s;
      s << field << "[" << i << "]: " << x << ": must be finite and "
        << (allow_zero ? ">= 0" : "> 0");
      return s.str();
    }
  }
  return {};
}

}  // namespace

// The delay_robust values are the output of design_lqr_for_delay / design_pdplus_for_delay
// (delay_design.hpp) run by `pendant-offline --design` with the default DelayDesignSpec (delays
// 0-20 ms, rotor lag 0 and 30 ms); README.md, "Presets", has the command and what they achieve.
// DELAY_ROBUST_PRESETS_BEGIN
// R = diag(r_force * [1, 1, 1], r_moment * [1, 1, 1]) with the paper's simulation Q.
constexpr double kLqrDelayRobustOd[2] = {0.0559321, 64.4894};  // r_force, r_moment
constexpr double kLqrDelayRobustUnderactuated[2] = {0.0353308, 8.37177};
// DELAY_ROBUST_PRESETS_END

std::optional<LqrParams> lqr_preset(std::string_view name, model::PlatformKind platform) noexcept {
  if (name == "default" || name == "paper_simulation") return LqrParams{};
  if (name == "paper_experiment") {
    LqrParams p;
    p.q_diag << 100, 100, 0.1, 0.01, 0.01, 1, 1, 0.1, 0.0001, 0.0001;
    return p;
  }
  if (name == "delay_robust") {
    LqrParams p;
    const double* r = platform == model::PlatformKind::kOmnidirectional
                          ? kLqrDelayRobustOd
                          : kLqrDelayRobustUnderactuated;
    p.r_diag << r[0], r[0], r[0], r[1], r[1], r[1];
    return p;
  }
  return std::nullopt;
}
std::optional<LqrParams> lqr_preset(std::string_view name) noexcept {
  return lqr_preset(name, model::PlatformKind::kPlanarThrust);
}
std::vector<std::string_view> lqr_preset_names() {
  return {"default", "paper_simulation", "paper_experiment", "delay_robust"};
}

std::optional<PdPlusParams> pdplus_preset(std::string_view name,
                                          model::PlatformKind /*platform*/) noexcept {
  if (name == "default" || name == "paper_simulation") return PdPlusParams{};
  if (name == "paper_experiment") {
    PdPlusParams p;
    p.kp_underactuated << 25, 25, 0.35;
    p.kd_underactuated << 10, 10, 0.13;
    return p;
  }
  if (name == "delay_robust") {
    PdPlusParams p;
    // DELAY_ROBUST_PDPLUS_BEGIN
    p.kp_od << 124.599, 124.599, 0.134599, 0.134599, 7.43967;
    p.kd_od << 45.8939, 45.8939, 0.772588, 0.772588, 1.2455;
    p.kp_underactuated << 0.63663, 0.63663, 0.485805;
    p.kd_underactuated << 35.8311, 35.8311, 0.37134;
    p.kn_underactuated << 0.709884, 9.79914, -14.1199, 6.57472, 0, 0;
    // DELAY_ROBUST_PDPLUS_END
    return p;
  }
  return std::nullopt;
}
std::optional<PdPlusParams> pdplus_preset(std::string_view name) noexcept {
  return pdplus_preset(name, model::PlatformKind::kPlanarThrust);
}
std::vector<std::string_view> pdplus_preset_names() {
  return {"default", "paper_simulation", "paper_experiment", "delay_robust"};
}

namespace {

std::string validate_lqr(const LqrParams& p, const std::string& prefix) {
  for (const std::string& problem :
       {check_vector((prefix + "lqr.q_diag").c_str(), p.q_diag, true),
        check_vector((prefix + "lqr.r_diag").c_str(), p.r_diag, false)}) {
    if (!problem.empty()) return problem;
  }
  return {};
}

std::string validate_pdplus(const PdPlusParams& p, const std::string& prefix) {
  for (const std::string& problem :
       {check_vector((prefix + "pdplus.kp_od").c_str(), p.kp_od, false),
        check_vector((prefix + "pdplus.kd_od").c_str(), p.kd_od, true),
        check_vector((prefix + "pdplus.kp_underactuated").c_str(), p.kp_underactuated, false),
        check_vector((prefix + "pdplus.kd_underactuated").c_str(), p.kd_underactuated, true)}) {
    if (!problem.empty()) return problem;
  }
  if (!p.kn_underactuated.allFinite()) return prefix + "pdplus.kn_underactuated: must be finite";
  for (Eigen::Index i = 0; i < 5; ++i) {
    if (!std::isfinite(p.setpoint_od(i))) {
      std::ostringstream s;
      s << prefix << "pdplus.setpoint_od[" << i << "]: " << p.setpoint_od(i) << ": must be finite";
      return s.str();
    }
  }
  return {};
}

}  // namespace

std::string validate(const ControlParams& params) {
  std::string problem = validate_lqr(params.lqr, "");
  if (problem.empty()) problem = validate_pdplus(params.pdplus, "");
  for (std::size_t k = 0; k < 3 && problem.empty(); ++k) {
    const std::string prefix =
        std::string(model::to_string(static_cast<model::PlatformKind>(k))) + ".";
    if (params.lqr_by_platform[k]) problem = validate_lqr(*params.lqr_by_platform[k], prefix);
    if (problem.empty() && params.pdplus_by_platform[k])
      problem = validate_pdplus(*params.pdplus_by_platform[k], prefix);
  }
  return problem;
}

LqrController::LqrController(model::PlatformKind platform, const model::PendulumModel& model,
                             const LqrParams& params) {
  ControlParams all;
  all.lqr = params;
  const std::string problem = validate(all);
  if (!problem.empty()) throw std::invalid_argument("LqrController: " + problem);
  const LinearModel lin = linearize(model, platform);
  const Eigen::MatrixXd sel = model::underactuation_matrix(platform);
  const Eigen::MatrixXd r = sel.transpose() * params.r_diag.asDiagonal() * sel;
  const Eigen::MatrixXd q = params.q_diag.asDiagonal();
  const LqrResult lqr = Lqr(lin.A, lin.B, q, r);
  k_full_ = sel * lqr.K;
}

model::Vector6d LqrController::step(const model::Vector10d& x, double /*t_s*/) noexcept {
  if (!x.allFinite()) return model::Vector6d::Zero();
  return -(k_full_ * x);
}

std::unique_ptr<Controller> make_controller(std::string_view name, model::PlatformKind platform,
                                            const model::PendulumModel& model,
                                            const ControlParams& params) {
  const std::string problem = validate(params);
  if (!problem.empty()) throw std::invalid_argument("make_controller: " + problem);
  if (name == "lqr")
    return std::make_unique<LqrController>(platform, model, params.lqr_for(platform));
  if (name == "pdplus")
    return std::make_unique<PdPlusController>(platform, model, params.pdplus_for(platform));
  std::string valid;
  for (const auto n : controller_names()) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("make_controller: unknown controller \"" + std::string(name) +
                              "\" (valid: " + valid + ")");
}

std::vector<std::string_view> controller_names() {
  return {"lqr", "pdplus"};
}

}  // namespace pendant::control
