#include "pendant/offline/simulation.hpp"

#include "pendant/offline/actuation_delay.hpp"

#include "pendant/metrics/run_metrics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::offline {

namespace {

/// The actuated part of a body wrench: od all six axes, pt/ma u_p = B^T u = [Fx, Fy, Mz].
allocation::WrenchVector actuated_part(model::PlatformKind kind, const model::Vector6d& u) {
  const model::UnderactuationMatrix b = model::underactuation_matrix(kind);
  return b.transpose() * u;
}

}  // namespace

SimulationResult simulate(const model::PendulumModel& model,
                          const allocation::PlatformGeometry& geometry,
                          control::Controller& controller, const SimulationSettings& s,
                          estimation::SimulatedEstimator* estimator) {
  if (!(s.duration_s > 0.0) || !(s.dt_control_s > 0.0) || !(s.dt_physics_s > 0.0) ||
      !std::isfinite(s.duration_s)) {
    throw std::invalid_argument(
        "simulation: duration_s, dt_control_s and dt_physics_s must be > 0");
  }
  const double ratio = s.dt_control_s / s.dt_physics_s;
  const long substeps = std::lround(ratio);
  if (substeps < 1 || std::abs(ratio - static_cast<double>(substeps)) > 1e-9) {
    throw std::invalid_argument("simulation: dt_physics_s: " + std::to_string(s.dt_physics_s) +
                                ": must divide dt_control_s = " + std::to_string(s.dt_control_s));
  }
  if (!s.initial_q.allFinite() || !s.initial_qdot.allFinite()) {
    throw std::invalid_argument("simulation: initial state must be finite");
  }

  const allocation::Allocator allocator(geometry);
  const long control_steps = std::lround(s.duration_s / s.dt_control_s);
  const double rest_potential = model.potential_energy(model::Vector5d::Zero());

  SimulationResult result;
  result.samples.reserve(static_cast<std::size_t>(control_steps + 1));
  model::Vector10d x;
  x << s.initial_q, s.initial_qdot;
  if (estimator != nullptr) estimator->observe(0.0, x);
  controller.reset(estimator != nullptr ? estimator->estimate(0.0) : x, 0.0);

  metrics::RunMetrics metrics(s.settle_threshold_rad);
  const auto rotors = geometry.body.cols();
  // Throws for a negative or non-finite delay / rotor lag. Before the first command arrives the
  // rotors are at zero thrust.
  ActuationDelay actuation(s.delay_s, s.rotor_time_constant_s, Eigen::VectorXd::Zero(rotors));
  for (long k = 0; k <= control_steps; ++k) {
    const double t = static_cast<double>(k) * s.dt_control_s;
    model::Vector10d x_hat = x;
    if (estimator != nullptr) {
      x_hat = estimator->estimate(t);
      estimator->record_error(x);
    }
    model::Vector6d u_cmd = controller.step(x_hat, t);
    if (!u_cmd.allFinite()) {
      ++result.nonfinite_wrench_count;
      u_cmd.setZero();
    }
    const auto alloc = allocator.allocate(actuated_part(geometry.kind, u_cmd));
    ++result.allocation_status_counts[static_cast<int>(alloc.status)];
    actuation.push(t, alloc.thrust_n);
    actuation.applied_at(t);
    const allocation::ThrustVector thrust_now = actuation.rotor_thrust();
    const model::Vector6d u_applied = geometry.body * thrust_now;

    // The thrust is held over the control period: the run's figures (E-hat, IAE, settling, ...)
    // accumulate it with dt_control, exactly as plant_sim's report does (core/metrics). Without a
    // delay or lag the rotors' thrust at t is the command of t.
    metrics.add(t, s.dt_control_s, x.head<5>(), thrust_now, geometry.max_thrust_n, alloc.reachable);
    result.samples.push_back(Sample{t, x, x_hat, u_cmd, u_applied, thrust_now,
                                    model.energy(x) - rest_potential, metrics.energy_hat(),
                                    alloc.reachable});
    if (k == control_steps) break;

    for (long j = 0; j < substeps; ++j) {
      const double a = t + static_cast<double>(j) * s.dt_physics_s;
      // One physics step, split where a delayed command takes effect inside it.
      actuation.advance(a, a + s.dt_physics_s,
                        [&](double t0, double t1, const Eigen::VectorXd& thrust) {
                          const model::Vector6d u = geometry.body * thrust;
                          if (estimator != nullptr) estimator->apply_wrench(u);
                          x = model.rk4_step(x, u, t1 - t0);
                        });
      if (estimator != nullptr) {
        estimator->observe(t + static_cast<double>(j + 1) * s.dt_physics_s, x);
      }
    }
    if (!x.allFinite()) {
      ++result.nonfinite_state_count;
      break;
    }
  }
  if (estimator != nullptr) result.estimation_rms = estimator->rms_error();
  const metrics::RunSummary summary = metrics.summary();
  result.max_abs_q_rad = summary.max_abs_q_rad;
  result.iae_q = summary.iae_q;
  result.energy_hat = summary.energy_hat;
  result.unreachable_fraction = summary.unreachable_fraction;
  result.rotor_saturation_fraction = summary.rotor_saturation_fraction;
  result.peak_thrust_n = summary.peak_thrust_n;
  // A run that blew up (non-finite state) never settled, whatever its last finite samples said.
  if (result.nonfinite_state_count == 0) result.settling_time_s = summary.settling_time_s;
  return result;
}

std::vector<std::complex<double>> closed_loop_eigenvalues(const model::PendulumModel& model,
                                                          control::Controller& controller) {
  model::Matrix10d a;
  model::Matrix10x6d b;
  model.f_jacobians(model::Vector10d::Zero(), model::Vector6d::Zero(), &a, &b);
  Eigen::Matrix<double, 6, 10> k_c;
  const double h = 1e-6;
  for (int i = 0; i < 10; ++i) {
    model::Vector10d e = model::Vector10d::Zero();
    e(i) = h;
    controller.reset(e, 0.0);
    const model::Vector6d plus = controller.step(e, 0.0);
    controller.reset(-e, 0.0);
    const model::Vector6d minus = controller.step(-e, 0.0);
    k_c.col(i) = (plus - minus) / (2.0 * h);
  }
  controller.reset(model::Vector10d::Zero(), 0.0);
  const Eigen::EigenSolver<model::Matrix10d> eig(a + b * k_c, false);
  std::vector<std::complex<double>> values(eig.eigenvalues().data(), eig.eigenvalues().data() + 10);
  std::sort(values.begin(), values.end(), [](const auto& l, const auto& r) {
    return l.real() != r.real() ? l.real() < r.real() : l.imag() < r.imag();
  });
  return values;
}

}  // namespace pendant::offline
