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
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return val[a] < val[b]; });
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
  const auto best = static_cast<std::size_t>(
      std::min_element(val.begin(), val.end()) - val.begin());
  return pts[best];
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

LqrDelayDesign design_lqr_for_delay(const model::PendulumModel& model,
                                    model::PlatformKind platform, const LqrParams& weights,
                                    const DelayDesignSpec& spec) {
  const LinearModel lin = linearize(model, platform);
  const Eigen::MatrixXd sel = model::underactuation_matrix(platform);
  const Eigen::MatrixXd q = weights.q_diag.asDiagonal();
  const Eigen::MatrixXd r = sel.transpose() * weights.r_diag.asDiagonal() * sel;
  LqrDelayDesign out;
  auto gain = [&](double log10_scale) {
    return Lqr(lin.A, lin.B, q, r * std::pow(10.0, log10_scale)).K;
  };
  auto worst = [&](double log10_scale) {
    ++out.evaluations;
    return delay_robustness(lin.A, lin.B, gain(log10_scale), spec).worst_spectral_radius;
  };
  // Coarse scan of log10 r over [-2, 5], then golden section around the best point.
  double best_s = 0.0, best_v = worst(0.0);
  for (double s = -2.0; s <= 5.0 + 1e-9; s += 0.5) {
    const double v = worst(s);
    if (v < best_v) {
      best_v = v;
      best_s = s;
    }
  }
  double lo = best_s - 0.5, hi = best_s + 0.5;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = hi - g * (hi - lo), d = lo + g * (hi - lo);
  double fc = worst(c), fd = worst(d);
  for (int it = 0; it < 30; ++it) {
    if (fc < fd) {
      hi = d;
      d = c;
      fd = fc;
      c = hi - g * (hi - lo);
      fc = worst(c);
    } else {
      lo = c;
      c = d;
      fc = fd;
      d = lo + g * (hi - lo);
      fd = worst(d);
    }
  }
  const double s = fc < fd ? c : d;
  const double chosen = (fc < fd ? fc : fd) < best_v ? s : best_s;
  out.r_scale = std::pow(10.0, chosen);
  out.params = weights;
  out.params.r_diag *= out.r_scale;
  out.K = gain(chosen);
  out.robustness = delay_robustness(lin.A, lin.B, out.K, spec);
  out.unscaled = delay_robustness(lin.A, lin.B, gain(0.0), spec);
  if (!(out.robustness.worst_spectral_radius < 1.0))
    throw std::runtime_error("design_lqr_for_delay: no R scale in [1e-2, 1e5] is stable over the "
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
      for (int i = 0; i < 6; ++i) p.kn_underactuated(i / 2, i % 2) = th(4 + i);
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
    th0.resize(10);
    th0 << std::log(start.kp_underactuated(0)), std::log(start.kp_underactuated(2)),
        std::log(std::max(start.kd_underactuated(0), 1e-3)),
        std::log(std::max(start.kd_underactuated(2), 1e-3)), 0, 0, 0, 0, 0, 0;
    for (int i = 0; i < 6; ++i) th0(4 + i) = start.kn_underactuated(i / 2, i % 2);
    step.resize(10);
    step << 0.7, 0.7, 0.7, 0.7, 2, 2, 2, 2, 2, 2;
  }
  PdPlusDelayDesign out;
  auto gain = [&](const PdPlusParams& p) {
    ControlParams cp;
    cp.pdplus = p;
    return linear_gain(model, platform, "pdplus", cp);
  };
  auto objective = [&](const Eigen::VectorXd& th) {
    return delay_robustness(a, b, gain(to_params(th)), spec).worst_spectral_radius;
  };
  out.start = delay_robustness(a, b, gain(start), spec);
  const Eigen::VectorXd best = nelder_mead(objective, th0, step, max_iterations, &out.evaluations);
  out.params = to_params(best);
  out.K = gain(out.params);
  out.robustness = delay_robustness(a, b, out.K, spec);
  if (!(out.robustness.worst_spectral_radius < 1.0))
    throw std::runtime_error("design_pdplus_for_delay: the result is not stable over the whole "
                             "delay grid (worst spectral radius " +
                             std::to_string(out.robustness.worst_spectral_radius) + ")");
  return out;
}

}  // namespace pendant::control
