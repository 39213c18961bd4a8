// Continuous-discrete extended Kalman filter with intermittent, multi-rate measurements
// (paper, section III). Pure: no I/O, no clock; time is passed in (seconds, any monotonic origin).
//
// State x = [q; qdot] (rad, rad/s), the model's joint coordinates (pendant/model/pendulum.hpp).
//
// Prediction: between two instants, xdot = f(x, u) is integrated with the model's RK4 and the
// covariance with Pdot = F P + P F^T + Q, also by RK4, with F = df/dx (process_jacobian: the
// dqdot block analytic, the dq block by dual numbers over the five angles, whose values are also
// RK4's first stage; F = [0 I; ..] halves F P) frozen at the start of each sub-step (sub-steps of
// at most max_step_s). With F frozen, the covariance ODE is linear and RK4 matches its exact
// solution to O((|lambda| h)^5): the fastest mode of the
// paper's pendulum (q4/q5, 30.5 rad/s at rest) gives |lambda| h = 0.06 at 2 ms, a local relative
// error ~1e-8. u is the body wrench actually commanded, held (zero-order hold). F is re-evaluated
// when it is max_step_s old or the held wrench changed, not at every measurement instant: the short
// hops between a sample time and the control tick reuse it, which is the same frozen-F
// approximation (the state moves less over a hop than over a sub-step) at half the cost.
//
// Measurements (lambda_i of the paper: a sensor that has not published is simply not applied):
// - orientation R_WB as a unit quaternion (either sign accepted; normalised). Residual
//   r = Log(R_pred^T R_meas), a body-frame rotation vector, so sign ambiguity and angle wrap never
//   arise; H = d/dx vee(skew(R_pred^T R(q))) at x_pred = [J_B,ang(q) 0] (analytic).
// - velocity of the platform centre of mass in the WORLD frame, m/s.
// - (optional, off by default) angular rate in the BODY frame, rad/s.
//   Both rate sensors are h = J_s(q) qdot: H = [d(J_s qdot)/dq, J_s] (rate_measurement_jacobian).
// Each update first predicts to its own sample time with the held wrench, then applies a
// Joseph-form correction (P stays symmetric positive definite) after a NIS chi-square gate.
//
// Out-of-order policy: REJECT AND COUNT. A measurement stamped before the filter time (by more than
// 1 us) is not applied and increments counters().out_of_order; the state is not touched. Apply the
// measurements of a control period in stamp order BEFORE predicting to the control instant:
//
//   model::PendulumModel model(model::PendulumParams{});
//   estimation::Ekf ekf(model, estimation::EkfParams{});
//   // first orientation sample: q1..q3 from it (q4 = q5 = 0), qdot = 0
//   ekf.initialize_from_orientation(t0, quat0);
//   Vector6d u = Vector6d::Zero();                  // wrench commanded from t0 on
//   every control tick t_k:
//     for (each new measurement m, in stamp order)   // stamps in (t_{k-1}, t_k]
//       ekf.update_orientation(m.t_s, m.q_world_body);    // or update_velocity(m.t_s,
//       m.v_world_mps)
//     ekf.predict_to(t_k, u);                         // u: the wrench in effect over (t_{k-1},
//     t_k] u = controller(ekf.state());                    // act on the estimate
//     ekf.hold_input(u);                              // used by updates stamped after t_k
//
// Robustness: non-finite times/measurements/wrenches are rejected without touching the state
// (counted); NIS above the gate is rejected (counted), but after max_consecutive_gated rejections
// in a row of one sensor the next one is accepted (counted as gate_reopened) so a filter that has
// lost track can recover. Every step method is noexcept and does not allocate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>

#include "pendant/model/pendulum.hpp"

namespace pendant::estimation {

using model::Matrix10d;
using model::Vector10d;
using model::Vector3d;
using model::Vector5d;
using model::Vector6d;

/// Chi-square quantile for 3 degrees of freedom at p = 0.999 (tables: 16.266).
inline constexpr double kChi2Dof3P999 = 16.266;

struct EkfParams {
  // Measurement noise, 1 sigma per axis (must match the sensors; see sensors::SensorParams).
  double orientation_noise_rad = 0.005;    ///< body-frame rotation vector
  double velocity_noise_mps = 0.02;        ///< world frame
  double angular_rate_noise_radps = 0.01;  ///< body frame
  bool use_angular_rate = false;           ///< third measurement; the paper uses two

  // Process noise: continuous-time white-noise spectral densities added to Pdot.
  double process_noise_q = 1e-8;     ///< on each q, rad^2/s (model and integration error)
  double process_noise_qdot = 0.01;  ///< on each qdot (unmodelled joint acceleration), rad^2/s^3

  // Initial standard deviations used by initialize_from_orientation.
  double initial_std_q123_rad = 0.05;  ///< q1..q3 given the orientation (q4 = q5 = 0 assumed)
  double initial_std_q45_rad = 0.1;    ///< q4, q5: not measured, assumed 0
  double initial_std_qdot_radps = 0.5;

  // Gates: NIS = r^T S^-1 r compared with a chi-square quantile (3 dof for every sensor).
  double nis_gate = kChi2Dof3P999;
  int max_consecutive_gated = 50;  ///< then the next sample is accepted anyway (gate_reopened)

  double max_step_s = 0.002;      ///< longest integration sub-step
  double max_prediction_s = 1.0;  ///< a longer jump is refused (time_jump): reset instead
};

/// Empty when valid, else "field: value: reason" for the first problem.
std::string validate(const EkfParams& params);

using Matrix3x10d = Eigen::Matrix<double, 3, 10>;
/// H of the orientation residual Log(R_pred^T R_meas) (body frame) at x: [J_B,ang(q) 0]
/// (analytic); optionally R_WB(q) too. Exposed so tests can check it against the model.
Matrix3x10d orientation_measurement_jacobian(const model::PendulumModel& model, const Vector10d& x,
                                             Eigen::Matrix3d* rotation_world_body) noexcept;

/// The rate sensors, both h(x) = J_s(q) qdot: one Jacobian function serves them.
enum class RateSensor : std::uint8_t {
  kVelocityWorld,    ///< centre of mass velocity in W, m/s: J_s = J_W,lin
  kAngularRateBody,  ///< angular velocity in B, rad/s: J_s = J_B,ang
};
/// H = [d(J_s(q) qdot)/dq, J_s(q)] at x (dq part by forward AD over q, qdot part exact);
/// optionally h(x) too.
Matrix3x10d rate_measurement_jacobian(RateSensor sensor, const model::PendulumModel& model,
                                      const Vector10d& x, Vector3d* h_of_x) noexcept;

/// A = df/dx at (x, u), the prediction's Jacobian: [0 I; dqddot/dq, dqddot/dqdot], the dq block by
/// forward-mode dual numbers over the five angles (model/dual.hpp), the dqdot block analytic
/// (c(q, qdot) is quadratic in qdot). Equals the model's f_jacobians A to rounding (tested) at a
/// fraction of its cost. Optionally f(x, u) too (the dual numbers' values), which the prediction
/// uses as its first Runge-Kutta stage. No allocation.
void process_jacobian(const model::PendulumModel& model, const Vector10d& x, const Vector6d& u,
                      Matrix10d* a, Vector10d* f_of_x = nullptr) noexcept;

enum class EkfStatus : std::uint8_t {
  kOk,              ///< applied
  kNotInitialized,  ///< initialise first (initialize / initialize_from_orientation)
  kNonFinite,       ///< NaN/Inf (or a zero quaternion) in the input: rejected, state untouched
  kGated,           ///< NIS above the gate: rejected
  kOutOfOrder,      ///< stamped before the filter time: rejected
  kTimeJump,        ///< more than max_prediction_s ahead: rejected
  kDisabled,        ///< measurement switched off by the parameters
  kNumericalFault,  ///< the result would be non-finite or S not positive definite: state untouched
};
const char* to_string(EkfStatus status) noexcept;

struct EkfCounters {
  std::uint64_t predictions = 0;  ///< predict_to calls that advanced time
  std::uint64_t orientation_updates = 0;
  std::uint64_t velocity_updates = 0;
  std::uint64_t angular_rate_updates = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t gated_orientation = 0;
  std::uint64_t gated_velocity = 0;
  std::uint64_t gated_angular_rate = 0;
  std::uint64_t gate_reopened = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t time_jumps = 0;
  std::uint64_t numerical_faults = 0;
  std::uint64_t not_initialized = 0;
};

/// The last update attempt of one sensor (accepted or gated).
struct Innovation {
  Vector3d residual = Vector3d::Zero();  ///< r = z - h(x_pred) (orientation: rotation vector)
  double nis = 0.0;                      ///< r^T S^-1 r
  bool valid = false;
};

class Ekf {
 public:
  /// Copies the model. @throws std::invalid_argument if validate(params) reports a problem.
  Ekf(const model::PendulumModel& model, const EkfParams& params);

  /// Starts at t_s from a given estimate and covariance (P0 must be symmetric positive definite).
  EkfStatus initialize(double t_s, const Vector10d& x0, const Matrix10d& p0) noexcept;
  /// Starts at t_s from an orientation sample: q1..q3 = intrinsic x-y-z angles of R_WB, q4 = q5 =
  /// 0, qdot = 0, P = diag of the initial_std_* parameters.
  EkfStatus initialize_from_orientation(double t_s,
                                        const Eigen::Quaterniond& q_world_body) noexcept;
  /// Back to uninitialised (counters are kept; reset_counters() clears them).
  void reset() noexcept;
  void reset_counters() noexcept { counters_ = EkfCounters{}; }

  /// Integrates from the filter time to t_s with u (body wrench [F; M], N and N m) held, and keeps
  /// u as the held wrench.
  EkfStatus predict_to(double t_s, const Vector6d& u_body_wrench) noexcept;
  /// Sets the wrench held from now on (used when an update predicts to its sample time).
  EkfStatus hold_input(const Vector6d& u_body_wrench) noexcept;

  /// Orientation R_WB sampled at t_s (either quaternion sign).
  EkfStatus update_orientation(double t_s, const Eigen::Quaterniond& q_world_body) noexcept;
  /// Centre of mass velocity in W (m/s) sampled at t_s.
  EkfStatus update_velocity(double t_s, const Vector3d& v_world_mps) noexcept;
  /// Angular velocity in B (rad/s) sampled at t_s; kDisabled unless params.use_angular_rate.
  EkfStatus update_angular_rate(double t_s, const Vector3d& w_body_radps) noexcept;

  bool initialized() const noexcept { return initialized_; }
  double time_s() const noexcept { return time_s_; }
  const Vector10d& state() const noexcept { return x_; }
  const Matrix10d& covariance() const noexcept { return p_; }
  const EkfCounters& counters() const noexcept { return counters_; }
  const Innovation& last_orientation_innovation() const noexcept { return innov_[0]; }
  const Innovation& last_velocity_innovation() const noexcept { return innov_[1]; }
  const Innovation& last_angular_rate_innovation() const noexcept { return innov_[2]; }
  const EkfParams& params() const noexcept { return params_; }
  const model::PendulumModel& model() const noexcept { return model_; }

 private:
  /// Checks and advances to t_s with the held wrench (shared by predict_to and the updates).
  EkfStatus advance_to(double t_s) noexcept;
  /// Gate + Joseph update with a 3-dimensional residual r = z - h, Jacobian H, noise sigma.
  EkfStatus correct(int sensor, const Vector3d& residual, const Matrix3x10d& h, double sigma,
                    std::uint64_t* accepted, std::uint64_t* gated) noexcept;
  EkfStatus check_time(double t_s) noexcept;
  /// Symmetrizes p and takes (x with its angles wrapped, p) as the state when both are finite;
  /// otherwise counts a numerical fault and keeps the previous state.
  EkfStatus commit(Vector10d x, Matrix10d p) noexcept;
  /// A rate sensor's update (velocity, angular rate): check, advance, z - h(x), correct.
  EkfStatus update_rate(RateSensor sensor, double t_s, const Vector3d& z) noexcept;

  model::PendulumModel model_;
  EkfParams params_;
  Matrix10d q_continuous_;  ///< Q, spectral density
  bool initialized_ = false;
  double time_s_ = 0.0;
  Vector10d x_ = Vector10d::Zero();
  Matrix10d p_ = Matrix10d::Identity();
  Vector6d u_held_ = Vector6d::Zero();
  // df/dx cache: evaluated at time jacobian_time_s_ with wrench jacobian_u_.
  Matrix10d jacobian_ = Matrix10d::Zero();
  Vector6d jacobian_u_ = Vector6d::Zero();
  double jacobian_time_s_ = 0.0;
  bool jacobian_valid_ = false;
  EkfCounters counters_;
  Innovation innov_[3];
  int consecutive_gated_[3] = {0, 0, 0};
};

}  // namespace pendant::estimation
