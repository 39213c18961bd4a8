#include "pendant/control/delay_design.hpp"

// See lqr.cpp: GCC 12 at -O3 reports false null dereferences inside Eigen's dynamic storage.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include "pendant/control/controller.hpp"
#include "pendant/control/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>

namespace pendant::control {
namespace {

// Nelder-Mead (standard coefficients 1, 2, 0.5, 0.5) minimising f from x0 with initial steps.
Eigen::VectorXd nelder_mead(const std::function<double(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x0, const Eigen::VectorXd& step, int iterations,
                            int* evaluations) {
  const auto n = x0.size();
  std::vector<Eigen::VectorXd> pts(static_cast<std::size_t>(n + 1), x0);
  std::vector<double> val(static_cast<std::size_t>(n + 1));
  for (Eigen::Index i = 0; i < n; ++i) pts[static_cast<std::size_t>(i + 1)](i) += step(i);
  for (std::size_t i = 0; i < pts.size(); ++i) val[i] = f(pts[i]);
  *evaluations += static_cast<int>(pts.size());
  std::vector<std::size_t> order(pts.size());
  for (int it = 0; it < iterations; ++it) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return val[a] < val[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[order.size() - 2];
    if (val[worst] - val[best] < 1e-10) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i + 1 < order.size(); ++i) centroid += pts[order[i]];
    centroid /= static_cast<double>(n);
    const Eigen::VectorXd xr = centroid + (centroid - pts[worst]);
    const double fr = f(xr);
    ++*evaluations;
    if (fr < val[best]) {
      const Eigen::VectorXd xe = centroid + 2.0 * (centroid - pts[worst]);
      const double fe = f(xe);
      ++*evaluations;
      if (fe < fr) {
        pts[worst] = xe;
        val[worst] = fe;
      } else {
        pts[worst] = xr;
        val[worst] = fr;
      }
    } else if (fr < val[second]) {
      pts[worst] = xr;
      val[worst] = fr;
    } else {
      const Eigen::VectorXd xc = centroid + 0.5 * (pts[worst] - centroid);
      const double fc = f(xc);
      ++*evaluations;
      if (fc < val[worst]) {
        pts[worst] = xc;
        val[worst] = fc;
      } else {
        for (std::size_t i = 0; i < pts.size(); ++i) {
          if (i == best) continue;
          pts[i] = pts[best] + 0.5 * (pts[i] - pts[best]);
          val[i] = f(pts[i]);
          ++*evaluations;
        }
      }
    }
  }
  const auto best =
      static_cast<std::size_t>(std::min_element(val.begin(), val.end()) - val.begin());
  return pts[best];
}

// Worst rho plus a steep penalty where the stability lags decay slower than min_decay_per_s.
double design_objective(const RobustnessReport& r, const DelayDesignSpec& spec) {
  const double limit = std::exp(-spec.min_decay_per_s * spec.period_s);
  return r.worst_spectral_radius + 100.0 * std::max(0.0, r.stability_worst_spectral_radius - limit);
}

bool meets_spec(const RobustnessReport& r, const DelayDesignSpec& spec) {
  (void)spec;  // min_decay_per_s is a target of the objective; stability is the requirement
  return r.worst_spectral_radius < 1.0 && r.stability_worst_spectral_radius < 1.0;
}

Eigen::MatrixXd actuated_b(const model::PendulumModel& model, model::PlatformKind platform) {
  return linearize(model, platform).B;
}

}  // namespace

RobustnessReport delay_robustness(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                  const Eigen::MatrixXd& K, const DelayDesignSpec& spec) {
  RobustnessReport rep;
  SampledLoop loop;
  loop.period_s = spec.period_s;
  rep.nominal_spectral_radius = delayed_spectral_radius(A, B, K, 0.0, loop);
  const long count = static_cast<long>(std::floor(spec.max_delay_s / spec.delay_step_s + 1e-9));
  rep.worst_spectral_radius = -1.0;
  for (const double lag : spec.actuator_time_constants_s) {
    loop.actuator_time_constant_s = lag;
    for (long i = 0; i <= count; ++i) {
      const double tau = static_cast<double>(i) * spec.delay_step_s;
      const double rho = delayed_spectral_radius(A, B, K, tau, loop);
      if (rho > rep.worst_spectral_radius) {
        rep.worst_spectral_radius = rho;
        rep.worst_delay_s = tau;
        rep.worst_time_constant_s = lag;
      }
    }
  }
  for (const double lag : spec.stability_time_constants_s) {
    loop.actuator_time_constant_s = lag;
    for (long i = 0; i <= count; ++i) {
      const double tau = static_cast<double>(i) * spec.delay_step_s;
      rep.stability_worst_spectral_radius = std::max(rep.stability_worst_spectral_radius,
                                                     delayed_spectral_radius(A, B, K, tau, loop));
    }
  }
  rep.nominal_decay_per_s = decay_rate_per_s(rep.nominal_spectral_radius, spec.period_s);
  rep.worst_decay_per_s = decay_rate_per_s(rep.worst_spectral_radius, spec.period_s);
  return rep;
}

Eigen::MatrixXd linear_gain(const model::PendulumModel& model, model::PlatformKind platform,
                            const std::string& law, const ControlParams& params) {
  auto controller = make_controller(law, platform, model, params);
  const Eigen::MatrixXd sel = model::underactuation_matrix(platform);
  Eigen::MatrixXd k(sel.cols(), 10);
  const double h = 1e-6;
  for (int i = 0; i < 10; ++i) {
    model::Vector10d e = model::Vector10d::Zero();
    e(i) = h;
    controller->reset(e, 0.0);
    const model::Vector6d plus = controller->step(e, 0.0);
    controller->reset(-e, 0.0);
    const model::Vector6d minus = controller->step(-e, 0.0);
    k.col(i) = -(sel.transpose() * (plus - minus)) / (2.0 * h);
  }
  return k;
}

LqrDelayDesign design_lqr_for_delay(const model::PendulumModel& model, model::PlatformKind platform,
                                    const LqrParams& weights, const DelayDesignSpec& spec) {
  const LinearModel lin = linearize(model, platform);
  const Eigen::MatrixXd sel = model::underactuation_matrix(platform);
  const Eigen::MatrixXd q = weights.q_diag.asDiagonal();
  const Eigen::MatrixXd r = sel.transpose() * weights.r_diag.asDiagonal() * sel;
  LqrDelayDesign out;
  // Diagonal of R' in the actuated axes: force axes scaled by e^th(0), moment axes by e^th(1).
  const Eigen::VectorXd axis_is_moment =
      sel.transpose() * (Eigen::VectorXd(6) << 0, 0, 0, 1, 1, 1).finished();
  auto gain = [&](const Eigen::VectorXd& th) {
    Eigen::VectorXd scale(sel.cols());
    for (Eigen::Index i = 0; i < scale.size(); ++i)
      scale(i) = std::exp(std::clamp(axis_is_moment(i) > 0.5 ? th(1) : th(0), -12.0, 14.0));
    return Lqr(lin.A, lin.B, q, scale.asDiagonal() * r).K;
  };
  auto objective = [&](const Eigen::VectorXd& th) {
    return design_objective(delay_robustness(lin.A, lin.B, gain(th), spec), spec);
  };
  // Start from the best of a coarse scan of a common scale, then both scales free.
  Eigen::VectorXd th = Eigen::VectorXd::Zero(2);
  double best = objective(th);
  ++out.evaluations;
  for (double s = -3.0; s <= 9.0 + 1e-9; s += 1.5) {
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(2, s);
    const double v = objective(c);
    ++out.evaluations;
    if (v < best) {
      best = v;
      th = c;
    }
  }
  th = nelder_mead(objective, th, Eigen::VectorXd::Constant(2, 1.0), 80, &out.evaluations);
  out.r_force = std::exp(th(0));
  out.r_moment = std::exp(th(1));
  out.params = weights;
  out.params.r_diag.head<3>() *= out.r_force;
  out.params.r_diag.tail<3>() *= out.r_moment;
  out.K = gain(th);
  out.robustness = delay_robustness(lin.A, lin.B, out.K, spec);
  out.unscaled = delay_robustness(lin.A, lin.B, gain(Eigen::VectorXd::Zero(2)), spec);
  if (!meets_spec(out.robustness, spec))
    throw std::runtime_error(
        "design_lqr_for_delay: no R scaling found that is stable over the "
        "whole delay grid (worst spectral radius " +
        std::to_string(out.robustness.worst_spectral_radius) + ")");
  return out;
}

PdPlusDelayDesign design_pdplus_for_delay(const model::PendulumModel& model,
                                          model::PlatformKind platform, const PdPlusParams& start,
                                          const DelayDesignSpec& spec, int max_iterations) {
  ControlParams check;
  check.pdplus = start;
  const std::string problem = validate(check);
  if (!problem.empty()) throw std::invalid_argument("design_pdplus_for_delay: " + problem);
  const Eigen::MatrixXd a = linearize(model, platform).A;
  const Eigen::MatrixXd b = actuated_b(model, platform);
  const bool od = platform == model::PlatformKind::kOmnidirectional;

  // Parameters: logarithms of the gains (x and y share one), and for pt/ma the six nullspace
  // damping entries (signed, N s).
  auto to_params = [&](const Eigen::VectorXd& th) {
    PdPlusParams p = start;
    auto e = [&](Eigen::Index i) { return std::exp(std::clamp(th(i), -12.0, 9.0)); };
    if (od) {
      p.kp_od << e(0), e(0), e(1), e(1), e(2);
      p.kd_od << e(3), e(3), e(4), e(4), e(5);
    } else {
      p.kp_underactuated << e(0), e(0), e(1);
      p.kd_underactuated << e(2), e(2), e(3);
      // Only the force rows: a nullspace term on Mz turns the yaw (a full turn from the paper's
      // initial condition), which cables do not tolerate.
      p.kn_underactuated.setZero();
      for (int i = 0; i < 4; ++i) p.kn_underactuated(i / 2, i % 2) = th(4 + i);
    }
    return p;
  };
  Eigen::VectorXd th0, step;
  if (od) {
    th0.resize(6);
    th0 << std::log(start.kp_od(0)), std::log(start.kp_od(2)), std::log(start.kp_od(4)),
        std::log(std::max(start.kd_od(0), 1e-3)), std::log(std::max(start.kd_od(2), 1e-3)),
        std::log(std::max(start.kd_od(4), 1e-3));
    step = Eigen::VectorXd::Constant(6, 0.7);
  } else {
    th0.resize(8);
    th0 << std::log(start.kp_underactuated(0)), std::log(start.kp_underactuated(2)),
        std::log(std::max(start.kd_underactuated(0), 1e-3)),
        std::log(std::max(start.kd_underactuated(2), 1e-3)), 0, 0, 0, 0;
    for (int i = 0; i < 4; ++i) th0(4 + i) = start.kn_underactuated(i / 2, i % 2);
    step.resize(8);
    step << 0.7, 0.7, 0.7, 0.7, 2, 2, 2, 2;
  }
  PdPlusDelayDesign out;
  auto gain = [&](const PdPlusParams& p) {
    ControlParams cp;
    cp.pdplus = p;
    return linear_gain(model, platform, "pdplus", cp);
  };
  auto objective = [&](const Eigen::VectorXd& th) {
    return design_objective(delay_robustness(a, b, gain(to_params(th)), spec), spec);
  };
  out.start = delay_robustness(a, b, gain(start), spec);
  // Phase 1 (from a start that may be unstable with delay): the worst rho over every lag alike,
  // which is smooth enough to walk into the stable region; phase 2: the design objective.
  auto phase1 = [&](const Eigen::VectorXd& th) {
    const RobustnessReport r = delay_robustness(a, b, gain(to_params(th)), spec);
    return std::max(r.worst_spectral_radius, r.stability_worst_spectral_radius);
  };
  const Eigen::VectorXd mid = nelder_mead(phase1, th0, step, max_iterations / 2, &out.evaluations);
  const Eigen::VectorXd best =
      nelder_mead(objective, mid, step * 0.5, max_iterations, &out.evaluations);
  out.params = to_params(best);
  out.K = gain(out.params);
  out.robustness = delay_robustness(a, b, out.K, spec);
  if (!meets_spec(out.robustness, spec))
    throw std::runtime_error(
        "design_pdplus_for_delay: the result is not stable over the whole "
        "delay grid (worst spectral radius " +
        std::to_string(out.robustness.worst_spectral_radius) + ")");
  return out;
}

}  // namespace pendant::control
