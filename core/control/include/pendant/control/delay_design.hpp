// Gains designed for the stack's latency (issue 22): static state-feedback laws whose sampled,
// delayed, lagged closed loop is stable and well damped for every sensing-to-actuation delay up to
// the staleness bound esc_output enforces (max_source_age_ms = 20) and for rotors with and without
// the ESCs' first-order lag.
//
// The robustness measure is exact for the linearised loop (delay.hpp): the spectral radius rho of
// the discrete closed loop at each (delay, lag) of a grid; rho^(t/T) bounds the slowest mode's
// envelope, so min over the design of max over the grid of rho is "the fastest decay that holds at
// every delay". Both designs keep the law's structure (a gain on x, no predictor state), so the
// controller service stays stateless and the bumpless swap is unchanged.
//
//  - LQR: K = lqr(A, B, Q, R') for the configured Q and R' = R with its force rows (Fx, Fy, Fz)
//    scaled by r_f and its moment rows (Mx, My, Mz) by r_m, chosen (Nelder-Mead on log r) to
//    minimise the worst rho. A larger r lowers that loop's crossover, which is what buys delay
//    margin (the fast attitude loops need it, the slow swing does not); Q (the paper's) is kept.
//  - PD+: Kp, Kd (x/y equal, yaw separate; od: x/y, roll/pitch, yaw) and, for pt/ma, the nullspace
//    damping gain D_n (F_x += -D_n v_n, pdplus.hpp; its Fx and Fy rows only: a term on Mz spins the
//    yaw a full turn from the paper's initial condition), chosen by Nelder-Mead on their logarithms
//    (D_n entries signed) from the given start, minimising the worst rho of the linearised law.
//
// Configuration-time code (seconds of linear algebra): run it offline (`pendant-offline --design`)
// and ship its result as a preset (params.hpp); the controller never runs it.
#pragma once

#include "pendant/control/delay.hpp"
#include "pendant/control/params.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

#include <Eigen/Core>

#include <vector>

namespace pendant::control {

struct DelayDesignSpec {
  double period_s = 0.002;      ///< controller period (500 Hz)
  double max_delay_s = 0.020;   ///< esc_output's max_source_age_ms
  double delay_step_s = 0.002;  ///< delay grid 0, step, ..., max
  /// Actuator lags over which the worst spectral radius is minimised: none (plant_sim applying
  /// esc_output's thrust reports; the transport delay alone).
  std::vector<double> actuator_time_constants_s{0.0};
  /// Lags at which the loop must stay stable at every grid delay (the result is refused otherwise)
  /// and should decay at >= min_decay_per_s (a penalty of the objective): the simulated ESCs' rotor
  /// lag (core/motor, 30 ms).
  std::vector<double> stability_time_constants_s{0.03};
  double min_decay_per_s = 0.1;
};

struct RobustnessReport {
  /// Over the stability lags (DelayDesignSpec::stability_time_constants_s); 0 if there are none.
  double stability_worst_spectral_radius = 0.0;
  double nominal_spectral_radius = 0.0;  ///< no delay, no lag
  double worst_spectral_radius = 0.0;    ///< max over the (delay, lag) grid
  double worst_delay_s = 0.0;
  double worst_time_constant_s = 0.0;
  /// Slowest decay rates (1/s) at those two points: -ln(rho) / T.
  double nominal_decay_per_s = 0.0;
  double worst_decay_per_s = 0.0;
};

/// The grid evaluation of a linear law u = -K x on (A, B).
/// @throws std::invalid_argument as delayed_closed_loop.
RobustnessReport delay_robustness(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                  const Eigen::MatrixXd& K, const DelayDesignSpec& spec);

/// d(step)/dx of a controller at the origin, restricted to the platform's actuated axes
/// (m x 10, u_act = -K x to first order). Central differences; exact for LQR.
Eigen::MatrixXd linear_gain(const model::PendulumModel& model, model::PlatformKind platform,
                            const std::string& law, const ControlParams& params);

struct LqrDelayDesign {
  LqrParams params;       ///< the weights with r_diag scaled by r_force / r_moment
  double r_force = 1.0;   ///< the chosen factor on R's Fx, Fy, Fz entries
  double r_moment = 1.0;  ///< on Mx, My, Mz
  Eigen::MatrixXd K;      ///< m x 10
  RobustnessReport robustness;
  RobustnessReport unscaled;  ///< the given weights (r_scale = 1), for comparison
  int evaluations = 0;
};

/// @throws std::invalid_argument / std::runtime_error as Lqr(); std::runtime_error when the result
///         is not stable over the whole grid.
LqrDelayDesign design_lqr_for_delay(const model::PendulumModel& model, model::PlatformKind platform,
                                    const LqrParams& weights, const DelayDesignSpec& spec);

struct PdPlusDelayDesign {
  PdPlusParams params;
  Eigen::MatrixXd K;  ///< linearised law, m x 10
  RobustnessReport robustness;
  RobustnessReport start;  ///< the starting gains, for comparison
  int evaluations = 0;
};

/// `max_iterations` bounds the Nelder-Mead iterations (each a few grid evaluations).
/// @throws std::invalid_argument for invalid start gains; std::runtime_error when the result is not
///         stable over the whole grid.
PdPlusDelayDesign design_pdplus_for_delay(const model::PendulumModel& model,
                                          model::PlatformKind platform, const PdPlusParams& start,
                                          const DelayDesignSpec& spec, int max_iterations = 400);

}  // namespace pendant::control
