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

std::optional<LqrParams> lqr_preset(std::string_view name) noexcept {
  if (name == "default") return LqrParams{};
  if (name == "paper_experiment") {
    LqrParams p;
    p.q_diag << 100, 100, 0.1, 0.01, 0.01, 1, 1, 0.1, 0.0001, 0.0001;
    return p;
  }
  return std::nullopt;
}
std::vector<std::string_view> lqr_preset_names() {
  return {"default", "paper_experiment"};
}

std::optional<PdPlusParams> pdplus_preset(std::string_view name) noexcept {
  if (name == "default") return PdPlusParams{};
  if (name == "paper_experiment") {
    PdPlusParams p;
    p.kp_underactuated << 25, 25, 0.35;
    p.kd_underactuated << 10, 10, 0.13;
    return p;
  }
  return std::nullopt;
}
std::vector<std::string_view> pdplus_preset_names() {
  return {"default", "paper_experiment"};
}

std::string validate(const ControlParams& params) {
  for (const std::string& problem :
       {check_vector("lqr.q_diag", params.lqr.q_diag, true),
        check_vector("lqr.r_diag", params.lqr.r_diag, false),
        check_vector("pdplus.kp_od", params.pdplus.kp_od, false),
        check_vector("pdplus.kd_od", params.pdplus.kd_od, true),
        check_vector("pdplus.kp_underactuated", params.pdplus.kp_underactuated, false),
        check_vector("pdplus.kd_underactuated", params.pdplus.kd_underactuated, true)}) {
    if (!problem.empty()) return problem;
  }
  for (Eigen::Index i = 0; i < 5; ++i) {
    if (!std::isfinite(params.pdplus.setpoint_od(i))) {
      std::ostringstream s;
      s << "pdplus.setpoint_od[" << i << "]: " << params.pdplus.setpoint_od(i)
        << ": must be finite";
      return s.str();
    }
  }
  return {};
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
  if (name == "lqr") return std::make_unique<LqrController>(platform, model, params.lqr);
  if (name == "pdplus") return std::make_unique<PdPlusController>(platform, model, params.pdplus);
  std::string valid;
  for (const auto n : controller_names()) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("make_controller: unknown controller \"" + std::string(name) +
                              "\" (valid: " + valid + ")");
}

std::vector<std::string_view> controller_names() {
  return {"lqr", "pdplus"};
}

}  // namespace pendant::control
