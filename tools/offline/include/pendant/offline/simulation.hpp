// The offline closed loop: nonlinear pendulum + controller + bounded allocation, no I/O.
//
// Timing: the plant x = [q; qdot] is integrated with fixed-step classical RK4 at dt_physics_s
// (default 1 ms; 0.5 ms and finer also work, it must divide the control period). The controller and
// the allocator run every dt_control_s (default 2 ms = 500 Hz) on the state at that instant; the
// rotor thrusts are held (zero-order hold) until the next control sample, and the plant receives
// the body wrench those bounded thrusts actually produce, u = body_matrix * F (not the commanded
// u).
//
// Delay (issue 22): with delay_s > 0 the thrusts computed at t_k reach the plant at t_k + delay_s
// (a transport delay from sensing to actuation on top of the sample-and-hold), and with
// rotor_time_constant_s > 0 each rotor follows them through a first-order lag (the ESC model of
// plant_sim's simulated ESCs). See actuation_delay.hpp.
#pragma once

#include "pendant/allocation/allocator.hpp"
#include "pendant/control/controller.hpp"
#include "pendant/estimation/simulated_estimator.hpp"
#include "pendant/model/pendulum.hpp"

#include <complex>
#include <cstdint>
#include <optional>
#include <vector>

namespace pendant::offline {

struct SimulationSettings {
  double duration_s = 15.0;
  double dt_control_s = 0.002;  ///< controller + allocation period (500 Hz)
  double dt_physics_s = 0.001;  ///< RK4 step; must divide dt_control_s
  model::Vector5d initial_q =
      (model::Vector5d() << 0.15, 0.2, 0.2, 0.0, 0.0).finished();  ///< paper V-A
  model::Vector5d initial_qdot = model::Vector5d::Zero();
  double settle_threshold_rad = 0.01;  ///< |q_i| bound of settling_time_s
  double delay_s = 0.0;                ///< sensing-to-actuation transport delay, s (>= 0)
  double rotor_time_constant_s = 0.0;  ///< first-order rotor lag, s (0: none)
};

/// One control sample (the state at t, what was commanded, what the rotors produced until t + dt).
struct Sample {
  double t_s;
  model::Vector10d x;                 ///< true state
  model::Vector10d x_hat;             ///< what the controller saw (= x without an estimator)
  model::Vector6d commanded_wrench;   ///< controller output, body frame
  model::Vector6d applied_wrench;     ///< body_matrix * F of the rotors at t, body frame
  allocation::ThrustVector thrust_n;  ///< rotor thrusts at t (the command of t - delay, lagged)
  double mechanical_energy_j;         ///< kinetic + potential relative to the hanging rest
  double energy_hat;                  ///< E-hat accumulated up to and including this sample
  bool reachable;
};

struct SimulationResult {
  std::vector<Sample> samples;
  // Summary metrics (see README for definitions).
  std::optional<double> settling_time_s;
  model::Vector5d max_abs_q_rad = model::Vector5d::Zero();
  model::Vector5d iae_q = model::Vector5d::Zero();  ///< rad s, rectangle rule at the control rate
  double energy_hat = 0.0;  ///< sum_k sum_i F_i pwm_i dt_control, pwm_i = sqrt(F_i / F_max)
  double unreachable_fraction = 0.0;  ///< control samples whose wrench was outside the thrust box
  double rotor_saturation_fraction = 0.0;  ///< rotor-samples at F_max
  double peak_thrust_n = 0.0;
  std::int64_t nonfinite_wrench_count = 0;  ///< controller outputs replaced by zero
  std::int64_t nonfinite_state_count = 0;   ///< plant state went non-finite (simulation stopped)
  std::int64_t allocation_status_counts[5] = {0, 0, 0, 0, 0};  ///< by AllocationStatus value
  /// RMS of x - x_hat per state over the control samples; only with an estimator.
  std::optional<model::Vector10d> estimation_rms;
};

/// Runs the closed loop. The controller is reset at t = 0 with the initial state (or, with an
/// estimator, with its first estimate). With `estimator` the controller acts on the EKF estimate
/// from the simulated multi-rate sensors, which sample the true state after every physics step;
/// without it, on the true state.
/// @throws std::invalid_argument for inconsistent settings (non-positive steps, dt_physics not
///         dividing dt_control, non-finite initial state, negative delay or rotor lag).
SimulationResult simulate(const model::PendulumModel& model,
                          const allocation::PlatformGeometry& geometry,
                          control::Controller& controller, const SimulationSettings& settings,
                          estimation::SimulatedEstimator* estimator = nullptr);

/// Linearisation of the closed loop at the origin: eig(A + B_u K_c) with A, B_u = df/dx, df/du at 0
/// and K_c = d(controller.step)/dx there (central differences of the controller at configuration
/// time; exact for the linear LQR law). Sorted by real part, then imaginary part.
std::vector<std::complex<double>> closed_loop_eigenvalues(const model::PendulumModel& model,
                                                          control::Controller& controller);

}  // namespace pendant::offline
