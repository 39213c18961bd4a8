// EKF behaviour in closed simulation: the truth is the model's own RK4 integrator driven by seeded
// white process noise on qdot (the same spectral density the filter assumes) and measured by the
// seeded multi-rate sensor simulator (500 Hz orientation, 100 Hz velocity, jitter 0.2 ms). Bounds
// are chi-square quantiles (Wilson-Hilferty approximation, accurate to <0.5 % for these dof) or
// stated requirements, never numbers taken from the filter's own output.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "pendant/estimation/ekf.hpp"
#include "pendant/sensors/measurement_models.hpp"
#include "pendant/sensors/sensor_simulator.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::estimation {
namespace {

constexpr double kTick = 0.002;  // 500 Hz control loop

// Unoptimised builds (the debug preset) run Eigen ~45x slower: they simulate less (fewer
// Monte-Carlo runs, shorter warm-ups) so the suite stays fast; every bound below is derived from
// these counts.
#ifdef __OPTIMIZE__
constexpr bool kOptimised = true;
#else
constexpr bool kOptimised = false;
#endif
constexpr int kMonteCarloRuns = kOptimised ? 50 : 8;
constexpr double kMonteCarloDuration = kOptimised ? 2.0 : 0.6;
constexpr double kWarmUp = kOptimised ? 1.0 : 0.5;
constexpr double kVelocityLoss = kOptimised ? 5.0 : 2.0;  // the 5 s in optimised builds

/// Chi-square quantile, Wilson-Hilferty: k (1 - 2/(9k) + z sqrt(2/(9k)))^3.
double chi2_quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}
constexpr double kZ995 = 2.5758;  // standard normal 99.5 % quantile (two-sided 99 %)

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

Vector10d estimation_error(const Vector10d& truth, const Vector10d& estimate) {
  Vector10d e = truth - estimate;
  for (int i = 0; i < 5; ++i) e(i) = wrap(e(i));
  return e;
}

bool symmetric_positive_definite(const Matrix10d& p) {
  if (!(p - p.transpose()).isZero(0.0)) return false;
  return Eigen::SelfAdjointEigenSolver<Matrix10d>(p).eigenvalues().minCoeff() > 0.0;
}

/// The paper's initial pose (section V-A): q = (0.15, 0.2, 0.2, 0, 0) rad, at rest.
Vector10d paper_initial_state() {
  Vector10d x = Vector10d::Zero();
  x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;
  return x;
}

/// A known, commanded wrench (small, smooth): exercises the u path of the prediction.
Vector6d commanded_wrench(double t) {
  Vector6d u;
  u << 1.5 * std::sin(2.0 * t), -1.0 * std::cos(1.3 * t), 0.0, 0.05 * std::sin(5.0 * t), 0.0,
      0.1 * std::sin(0.7 * t);
  return u;
}

struct Trace {
  std::vector<double> t;
  std::vector<Vector10d> error;
  std::vector<double> nees;
  std::vector<double> nis_orientation;  ///< latest orientation NIS at each tick
  std::vector<double> nis_velocity;
  std::vector<Matrix10d> covariance;
  bool always_spd = true;
};

/// Closed simulation of truth + sensors + EKF over `duration_s`, ticking at 500 Hz.
class Scenario {
 public:
  Scenario(std::uint64_t seed, const Vector10d& x_true0)
      : model_(model::PendulumParams{}),
        ekf_(model_, params_),
        sensors_(model_, sensors::SensorParams{}, seed),
        rng_(seed ^ 0x9e3779b97f4a7c15ull),
        x_true_(x_true0) {}

  Ekf& ekf() { return ekf_; }
  sensors::SensorSimulator& sensors() { return sensors_; }
  const model::PendulumModel& model() const { return model_; }
  const Vector10d& truth() const { return x_true_; }
  std::mt19937_64& rng() { return rng_; }
  double time() const { return t_; }

  void run(double duration_s, Trace* trace) {
    const int ticks = static_cast<int>(std::lround(duration_s / kTick));
    std::normal_distribution<double> normal(0.0, 1.0);
    const double qdot_noise = std::sqrt(params_.process_noise_qdot * kTick);
    for (int k = 0; k < ticks; ++k) {
      const double t_next = t_ + kTick;
      const Vector6d u = commanded_wrench(t_);  // held over (t_, t_next]
      ekf_.hold_input(u);
      // Sensor samples inside this control period, at their own (jittered) instants.
      while (sensors_.next_sample_time_s() <= t_next) {
        const double ts = sensors_.next_sample_time_s();
        advance_truth(ts, u);
        const sensors::SensorOutput out = sensors_.sample(ts, x_true_);
        if (out.orientation)
          ekf_.update_orientation(out.orientation->t_s, out.orientation->q_world_body);
        if (out.velocity) ekf_.update_velocity(out.velocity->t_s, out.velocity->v_world_mps);
      }
      advance_truth(t_next, u);
      // Discrete equivalent of white acceleration noise of density process_noise_qdot.
      for (int i = 5; i < 10; ++i) x_true_(i) += qdot_noise * normal(rng_);
      ekf_.predict_to(t_next, u);
      if (trace != nullptr) record(trace);
    }
  }

 private:
  void advance_truth(double t, const Vector6d& u) {
    while (t - t_ > 1e-12) {
      const double h = std::min(t - t_, 0.001);
      x_true_ = model_.rk4_step(x_true_, u, h);
      t_ += h;
    }
    t_ = t;
  }
  void record(Trace* trace) {
    const Vector10d e = estimation_error(x_true_, ekf_.state());
    const Matrix10d& p = ekf_.covariance();
    trace->t.push_back(t_);
    trace->error.push_back(e);
    trace->nees.push_back(e.dot(p.llt().solve(e)));
    trace->nis_orientation.push_back(ekf_.last_orientation_innovation().nis);
    trace->nis_velocity.push_back(ekf_.last_velocity_innovation().nis);
    trace->covariance.push_back(p);
    if (!symmetric_positive_definite(p)) trace->always_spd = false;
  }

  EkfParams params_;
  model::PendulumModel model_;
  Ekf ekf_;
  sensors::SensorSimulator sensors_;
  std::mt19937_64 rng_;
  Vector10d x_true_;
  double t_ = 0.0;
};

Matrix10d initial_covariance(double std_q, double std_qdot) {
  Matrix10d p = Matrix10d::Zero();
  p.diagonal().head<5>().setConstant(std_q * std_q);
  p.diagonal().tail<5>().setConstant(std_qdot * std_qdot);
  return p;
}

// ---- measurement Jacobians ----

TEST(MeasurementJacobians, MatchTheModelsJacobiansAndFiniteDifferences) {
  const model::PendulumModel m(model::PendulumParams{});
  Vector10d x;
  x << 0.15, 0.2, 0.2, 0.05, -0.04, 0.3, -0.2, 0.1, 0.6, 0.4;
  const Vector5d q = x.head<5>();
  // Orientation: a joint rate qdot turns the body at w_B = J_B,ang qdot, so H = [J_B,ang 0].
  const Eigen::Matrix<double, 3, 10> h_o = orientation_measurement_jacobian(m, x, nullptr);
  EXPECT_TRUE(h_o.leftCols<5>().isApprox(m.body_jacobian<double>(q).bottomRows<3>(), 1e-10));
  EXPECT_TRUE(h_o.rightCols<5>().isZero());
  // Velocity: linear in qdot with J_W,lin, and its q-derivative against central differences.
  Vector3d v;
  const Eigen::Matrix<double, 3, 10> h_v =
      rate_measurement_jacobian(RateSensor::kVelocityWorld, m, x, &v);
  EXPECT_TRUE(h_v.rightCols<5>().isApprox(m.world_jacobian<double>(q).topRows<3>(), 1e-12));
  EXPECT_TRUE(v.isApprox(sensors::velocity_world<double>(m, x), 1e-14));
  for (int i = 0; i < 5; ++i) {
    const double step = 1e-6;
    Vector10d plus = x, minus = x;
    plus(i) += step;
    minus(i) -= step;
    const Vector3d fd =
        (sensors::velocity_world<double>(m, plus) - sensors::velocity_world<double>(m, minus)) /
        (2.0 * step);
    EXPECT_TRUE(h_v.col(i).isApprox(fd, 1e-6)) << "q" << i + 1;
  }
  Vector3d w;
  const Eigen::Matrix<double, 3, 10> h_w =
      rate_measurement_jacobian(RateSensor::kAngularRateBody, m, x, &w);
  EXPECT_TRUE(h_w.rightCols<5>().isApprox(m.body_jacobian<double>(q).bottomRows<3>(), 1e-12));
  EXPECT_TRUE(w.isApprox(sensors::angular_rate_body<double>(m, x), 1e-14));
  for (int i = 0; i < 5; ++i) {
    const double step = 1e-6;
    Vector10d plus = x, minus = x;
    plus(i) += step;
    minus(i) -= step;
    const Vector3d fd = (sensors::angular_rate_body<double>(m, plus) -
                         sensors::angular_rate_body<double>(m, minus)) /
                        (2.0 * step);
    EXPECT_TRUE(h_w.col(i).isApprox(fd, 1e-6)) << "q" << i + 1;
  }
}

TEST(ProcessJacobian, EqualsTheModelsAutodiffJacobianAwayFromRest) {
  // The prediction's A (half analytic) against the model's full forward-mode AD of f, at moving
  // states and under a wrench, where every block of A is non-zero.
  const model::PendulumModel m(model::PendulumParams{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), rate(-2.0, 2.0), force(-5.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    Vector10d x;
    for (int i = 0; i < 5; ++i) x(i) = angle(rng);
    for (int i = 5; i < 10; ++i) x(i) = rate(rng);
    Vector6d u;
    for (int i = 0; i < 6; ++i) u(i) = force(rng);
    Matrix10d a_model, a;
    m.f_jacobians(x, u, &a_model, nullptr);
    process_jacobian(m, x, u, &a);
    EXPECT_LE((a - a_model).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + a_model.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\n"
        << a - a_model;
  }
}

// ---- convergence ----

TEST(Ekf, ConvergesFromQOffByPointOneRadWithinPointTwoSeconds) {
  Scenario s(1, paper_initial_state());
  Vector10d x0 = paper_initial_state();
  x0.head<5>().array() += 0.1;  // every joint 0.1 rad off
  ASSERT_EQ(s.ekf().initialize(0.0, x0, initial_covariance(0.15, 0.3)), EkfStatus::kOk);
  Trace trace;
  s.run(kOptimised ? 3.0 : 1.0, &trace);
  // Requirement: from 0.2 s on, every joint angle within 0.01 rad (a tenth of the initial error)
  // and every joint rate within 0.2 rad/s.
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    if (trace.t[k] < 0.2) continue;
    ASSERT_LT(trace.error[k].head<5>().cwiseAbs().maxCoeff(), 0.01) << "t = " << trace.t[k];
    ASSERT_LT(trace.error[k].tail<5>().cwiseAbs().maxCoeff(), 0.2) << "t = " << trace.t[k];
  }
  double settled_s = 0.0;  // last instant the angle error was still >= 0.01 rad (for the record)
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    if (trace.error[k].head<5>().cwiseAbs().maxCoeff() >= 0.01) settled_s = trace.t[k];
  }
  std::printf("angle error below 0.01 rad for good after %.3f s\n", settled_s);
  EXPECT_TRUE(trace.always_spd);
  EXPECT_EQ(s.ekf().counters().numerical_faults, 0u);
}

TEST(Ekf, InitialisesFromTheFirstOrientationSample) {
  const model::PendulumModel m(model::PendulumParams{});
  Ekf ekf(m, EkfParams{});
  Vector5d q;
  q << 0.3, -0.4, 1.2, 0.0, 0.0;
  ASSERT_EQ(ekf.initialize_from_orientation(2.0, sensors::attitude_quaternion(m, q)),
            EkfStatus::kOk);
  EXPECT_TRUE(ekf.state().head<5>().isApprox(q, 1e-12));
  EXPECT_TRUE(ekf.state().tail<5>().isZero());
  EXPECT_EQ(ekf.time_s(), 2.0);
  const EkfParams p;
  EXPECT_DOUBLE_EQ(ekf.covariance()(3, 3), p.initial_std_q45_rad * p.initial_std_q45_rad);

  // And the filter started that way tracks the paper's free oscillation.
  Scenario s(2, paper_initial_state());
  // A first sample as the sensor gives it: truth perturbed by a 1-sigma body-frame rotation.
  const Eigen::Matrix3d measured =
      sensors::attitude<double>(s.model(), Vector5d(s.truth().head<5>())) *
      sensors::rotation_exp(Vector3d(0.005, -0.005, 0.005));
  ASSERT_EQ(s.ekf().initialize_from_orientation(0.0, sensors::canonical_quaternion(measured)),
            EkfStatus::kOk);
  Trace trace;
  s.run(kWarmUp, &trace);
  EXPECT_LT(trace.error.back().head<5>().cwiseAbs().maxCoeff(), 0.01);
}

// ---- consistency over Monte-Carlo runs ----

TEST(Ekf, NeesNisWithinChiSquareBoundsAndQ45EstimatedOverMonteCarloRuns) {
  constexpr int kRuns = kMonteCarloRuns;
  constexpr double kDuration = kMonteCarloDuration;
  constexpr int kEvery = 50;  // check at every 0.1 s
  const Matrix10d p0 = initial_covariance(0.05, 0.2);
  const Matrix10d l0 = p0.llt().matrixL();
  std::vector<double> nees_sum, nis_o_sum, nis_v_sum;
  double q45_sq_sum = 0.0;
  int q45_count = 0;
  double q45_max = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    Scenario s(100 + static_cast<std::uint64_t>(run), paper_initial_state());
    std::normal_distribution<double> normal(0.0, 1.0);
    Vector10d n;
    for (int i = 0; i < 10; ++i) n(i) = normal(s.rng());
    // Initial error drawn from P0, so NEES is chi-square(10) from the start if the filter is right.
    ASSERT_EQ(s.ekf().initialize(0.0, paper_initial_state() + l0 * n, p0), EkfStatus::kOk);
    Trace trace;
    s.run(kDuration, &trace);
    ASSERT_TRUE(trace.always_spd) << "run " << run;
    if (nees_sum.empty()) {
      nees_sum.assign(trace.t.size(), 0.0);
      nis_o_sum.assign(trace.t.size(), 0.0);
      nis_v_sum.assign(trace.t.size(), 0.0);
    }
    for (std::size_t k = 0; k < trace.t.size(); ++k) {
      nees_sum[k] += trace.nees[k];
      nis_o_sum[k] += trace.nis_orientation[k];
      nis_v_sum[k] += trace.nis_velocity[k];
      if (trace.t[k] >= 0.5 * kDuration) {
        for (int i = 3; i < 5; ++i) {
          q45_sq_sum += trace.error[k](i) * trace.error[k](i);
          q45_max = std::max(q45_max, std::abs(trace.error[k](i)));
          ++q45_count;
        }
      }
    }
  }
  // Run-averaged NEES ~ chi2(10 R)/R and NIS ~ chi2(3 R)/R; two-sided 99 % bounds.
  const double nees_lo = chi2_quantile(10.0 * kRuns, -kZ995) / kRuns;
  const double nees_hi = chi2_quantile(10.0 * kRuns, kZ995) / kRuns;
  const double nis_lo = chi2_quantile(3.0 * kRuns, -kZ995) / kRuns;
  const double nis_hi = chi2_quantile(3.0 * kRuns, kZ995) / kRuns;
  int checked = 0, nees_in = 0, nis_o_in = 0, nis_v_in = 0;
  for (std::size_t k = kEvery - 1; k < nees_sum.size(); k += kEvery) {
    ++checked;
    const double nees = nees_sum[k] / kRuns, nis_o = nis_o_sum[k] / kRuns,
                 nis_v = nis_v_sum[k] / kRuns;
    if (nees >= nees_lo && nees <= nees_hi) ++nees_in;
    if (nis_o >= nis_lo && nis_o <= nis_hi) ++nis_o_in;
    if (nis_v >= nis_lo && nis_v <= nis_hi) ++nis_v_in;
    std::printf("t %.2f  NEES %.2f [%.2f %.2f]  NIS_o %.2f  NIS_v %.2f [%.2f %.2f]\n",
                0.002 * static_cast<double>(k + 1), nees, nees_lo, nees_hi, nis_o, nis_v, nis_lo,
                nis_hi);
  }
  // 99 % bounds at 10-20 instants: expect ~0.1-0.2 outside by chance; require 90 % inside.
  EXPECT_GE(nees_in, (9 * checked) / 10) << nees_in << " of " << checked;
  EXPECT_GE(nis_o_in, (9 * checked) / 10) << nis_o_in << " of " << checked;
  EXPECT_GE(nis_v_in, (9 * checked) / 10) << nis_v_in << " of " << checked;

  // q4, q5 (never measured directly): requirement RMS <= 5 mrad and max <= 20 mrad over the second
  // half of each run (after 1 s).
  const double q45_rms = std::sqrt(q45_sq_sum / q45_count);
  std::printf("%d runs of %.1f s; q4/q5 over the second half: RMS %.4f rad, max %.4f rad\n", kRuns,
              kDuration, q45_rms, q45_max);
  EXPECT_LT(q45_rms, 0.005);
  EXPECT_LT(q45_max, 0.02);
}

// ---- intermittent measurements ----

TEST(Ekf, VelocityStopsCovarianceGrowsEstimateStaysBoundedForFiveSeconds) {
  Scenario s(7, paper_initial_state());
  ASSERT_EQ(s.ekf().initialize(0.0, paper_initial_state(), initial_covariance(0.05, 0.2)),
            EkfStatus::kOk);
  s.run(2.0 * kWarmUp, nullptr);
  const Matrix10d p_before = s.ekf().covariance();
  const std::uint64_t velocity_updates = s.ekf().counters().velocity_updates;
  EXPECT_GT(velocity_updates, static_cast<std::uint64_t>(95.0 * 2.0 * kWarmUp));  // 100 Hz

  s.sensors().set_enabled(sensors::Sensor::kVelocity, false);  // lambda_velocity = 0 from now on
  Trace trace;
  s.run(kVelocityLoss, &trace);
  EXPECT_EQ(s.ekf().counters().velocity_updates, velocity_updates);  // nothing applied
  const Matrix10d& p_after = s.ekf().covariance();
  // Without velocity the rates are less well known: their variance grows.
  EXPECT_GT(p_after.block(5, 5, 5, 5).trace(), 1.2 * p_before.block(5, 5, 5, 5).trace());
  EXPECT_GT(p_after.trace(), p_before.trace());
  EXPECT_TRUE(trace.always_spd);
  // No divergence: errors bounded over the whole 5 s (2 s unoptimised) and consistent with the
  // filter's covariance (single-run NEES below the chi-square(10) 99.99 % quantile, 35.6, at every
  // tick).
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    ASSERT_TRUE(trace.error[k].allFinite());
    ASSERT_LT(trace.error[k].head<5>().cwiseAbs().maxCoeff(), 0.05) << "t = " << trace.t[k];
    ASSERT_LT(trace.error[k].tail<5>().cwiseAbs().maxCoeff(), 0.5) << "t = " << trace.t[k];
    ASSERT_LT(trace.nees[k], chi2_quantile(10.0, 3.719)) << "t = " << trace.t[k];
  }
}

TEST(Ekf, NoMeasurementMeansPurePrediction) {
  // lambda_i = 0 for every sensor: the update is never applied, x follows the model exactly.
  const model::PendulumModel m(model::PendulumParams{});
  Ekf ekf(m, EkfParams{});
  ASSERT_EQ(ekf.initialize(0.0, paper_initial_state(), initial_covariance(0.05, 0.2)),
            EkfStatus::kOk);
  Vector10d x = paper_initial_state();
  double previous_trace = ekf.covariance().trace();
  for (int k = 1; k <= 100; ++k) {
    const Vector6d u = commanded_wrench(kTick * (k - 1));
    ASSERT_EQ(ekf.predict_to(kTick * k, u), EkfStatus::kOk);
    x = m.rk4_step(x, u, kTick);
  }
  EXPECT_LT(estimation_error(x, ekf.state()).norm(), 1e-9);
  EXPECT_GT(ekf.covariance().trace(), previous_trace);
  previous_trace = ekf.covariance().trace();
  EXPECT_TRUE(symmetric_positive_definite(ekf.covariance()));
}

// ---- robustness ----

/// A filter that has tracked the paper's oscillation for 1 s.
Scenario converged(std::uint64_t seed) {
  Scenario s(seed, paper_initial_state());
  EXPECT_EQ(s.ekf().initialize(0.0, paper_initial_state(), initial_covariance(0.05, 0.2)),
            EkfStatus::kOk);
  s.run(kWarmUp, nullptr);
  return s;
}

void expect_untouched(const Ekf& ekf, const Vector10d& x, const Matrix10d& p, double t) {
  EXPECT_EQ(ekf.state(), x);
  EXPECT_EQ(ekf.covariance(), p);
  EXPECT_EQ(ekf.time_s(), t);
}

TEST(Ekf, NonFiniteInputsAreRejectedCountedAndLeaveTheStateUntouched) {
  Scenario s = converged(11);
  Ekf& ekf = s.ekf();
  const Vector10d x = ekf.state();
  const Matrix10d p = ekf.covariance();
  const double t = ekf.time_s();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::uint64_t before = ekf.counters().rejected_non_finite;

  EXPECT_EQ(ekf.update_velocity(t + 0.001, Vector3d(0.1, nan, 0.0)), EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.update_orientation(t + 0.001, Eigen::Quaterniond(nan, 0, 0, 0)),
            EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.update_orientation(t + 0.001, Eigen::Quaterniond(0, 0, 0, 0)),
            EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.update_velocity(nan, Vector3d::Zero()), EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.predict_to(inf, Vector6d::Zero()), EkfStatus::kNonFinite);
  Vector6d bad_u = Vector6d::Zero();
  bad_u(2) = inf;
  EXPECT_EQ(ekf.predict_to(t + 0.002, bad_u), EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.hold_input(bad_u), EkfStatus::kNonFinite);
  EXPECT_EQ(ekf.counters().rejected_non_finite, before + 7);
  expect_untouched(ekf, x, p, t);
  // Still working afterwards.
  EXPECT_EQ(ekf.predict_to(t + 0.002, Vector6d::Zero()), EkfStatus::kOk);
  EXPECT_TRUE(ekf.state().allFinite());
}

TEST(Ekf, OutliersAreGatedAndCounted) {
  Scenario s = converged(12);
  Ekf& ekf = s.ekf();
  const double t = ekf.time_s();
  const Vector10d truth = s.truth();
  // Velocity 1 m/s off (50 sigma of the sensor): far outside the chi-square(3) 99.9 % gate.
  const Vector3d v = sensors::velocity_world<double>(s.model(), truth) + Vector3d(1.0, 0.0, 0.0);
  const Vector10d x = ekf.state();
  const Matrix10d p = ekf.covariance();
  EXPECT_EQ(ekf.update_velocity(t, v), EkfStatus::kGated);
  EXPECT_EQ(ekf.counters().gated_velocity, 1u);
  EXPECT_GT(ekf.last_velocity_innovation().nis, EkfParams{}.nis_gate);
  expect_untouched(ekf, x, p, t);
  // Orientation 0.3 rad off about body z.
  const Eigen::Matrix3d r = sensors::attitude<double>(s.model(), Vector5d(truth.head<5>())) *
                            sensors::rotation_exp(Vector3d(0.0, 0.0, 0.3));
  EXPECT_EQ(ekf.update_orientation(t, Eigen::Quaterniond(r)), EkfStatus::kGated);
  EXPECT_EQ(ekf.counters().gated_orientation, 1u);
  expect_untouched(ekf, x, p, t);
  // A truthful sample right after is accepted.
  EXPECT_EQ(ekf.update_orientation(t, sensors::attitude_quaternion(s.model(), truth.head<5>())),
            EkfStatus::kOk);
}

TEST(Ekf, PersistentDisagreementReopensTheGate) {
  Scenario s = converged(13);
  Ekf& ekf = s.ekf();
  const double t = ekf.time_s();
  const Vector3d v =
      sensors::velocity_world<double>(s.model(), s.truth()) + Vector3d(1.0, 0.0, 0.0);
  const int limit = EkfParams{}.max_consecutive_gated;
  for (int i = 0; i < limit; ++i) ASSERT_EQ(ekf.update_velocity(t, v), EkfStatus::kGated);
  EXPECT_EQ(ekf.update_velocity(t, v), EkfStatus::kOk);
  EXPECT_EQ(ekf.counters().gate_reopened, 1u);
}

TEST(Ekf, QuaternionSignDoesNotMatter) {
  Scenario a = converged(14), b = converged(14);
  const Eigen::Quaterniond q =
      sensors::attitude_quaternion(a.model(), a.truth().head<5>()) *
      Eigen::Quaterniond(sensors::rotation_exp(Vector3d(0.004, -0.003, 0.002)));
  const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  const double t = a.ekf().time_s() + 0.0005;
  ASSERT_EQ(a.ekf().update_orientation(t, q), EkfStatus::kOk);
  ASSERT_EQ(b.ekf().update_orientation(t, minus_q), EkfStatus::kOk);
  EXPECT_TRUE(a.ekf().state().isApprox(b.ekf().state(), 1e-12));
}

TEST(Ekf, OutOfOrderMeasurementsAreRejectedAndCounted) {
  Scenario s = converged(15);
  Ekf& ekf = s.ekf();
  const double t = ekf.time_s();
  const Vector10d x = ekf.state();
  const Matrix10d p = ekf.covariance();
  const Vector3d v = sensors::velocity_world<double>(s.model(), s.truth());
  EXPECT_EQ(ekf.update_velocity(t - 0.003, v), EkfStatus::kOutOfOrder);
  EXPECT_EQ(ekf.update_orientation(t - 0.0005,
                                   sensors::attitude_quaternion(s.model(), s.truth().head<5>())),
            EkfStatus::kOutOfOrder);
  EXPECT_EQ(ekf.predict_to(t - 0.001, Vector6d::Zero()), EkfStatus::kOutOfOrder);
  EXPECT_EQ(ekf.counters().out_of_order, 3u);
  expect_untouched(ekf, x, p, t);
  // A stamp equal to the filter time is in order.
  EXPECT_EQ(ekf.update_velocity(t, v), EkfStatus::kOk);
}

TEST(Ekf, TimeJumpsResetAndUninitialisedUse) {
  const model::PendulumModel m(model::PendulumParams{});
  Ekf ekf(m, EkfParams{});
  EXPECT_EQ(ekf.predict_to(0.1, Vector6d::Zero()), EkfStatus::kNotInitialized);
  EXPECT_EQ(ekf.update_velocity(0.1, Vector3d::Zero()), EkfStatus::kNotInitialized);
  ASSERT_EQ(ekf.initialize_from_orientation(0.0, Eigen::Quaterniond::Identity()), EkfStatus::kOk);
  EXPECT_EQ(ekf.predict_to(5.0, Vector6d::Zero()), EkfStatus::kTimeJump);  // > max_prediction_s
  EXPECT_EQ(ekf.counters().time_jumps, 1u);
  EXPECT_EQ(ekf.time_s(), 0.0);
  ekf.reset();
  EXPECT_FALSE(ekf.initialized());
  EXPECT_EQ(ekf.predict_to(0.1, Vector6d::Zero()), EkfStatus::kNotInitialized);
  EXPECT_EQ(ekf.counters().not_initialized, 3u);
  ASSERT_EQ(ekf.initialize_from_orientation(5.0, Eigen::Quaterniond::Identity()), EkfStatus::kOk);
  EXPECT_EQ(ekf.predict_to(5.1, Vector6d::Zero()), EkfStatus::kOk);
  Matrix10d not_pd = Matrix10d::Identity();
  not_pd(0, 0) = -1.0;
  EXPECT_EQ(ekf.initialize(0.0, Vector10d::Zero(), not_pd), EkfStatus::kNumericalFault);
}

TEST(Ekf, AngularRateIsOffByDefaultAndUsableWhenSwitchedOn) {
  const model::PendulumModel m(model::PendulumParams{});
  Ekf off(m, EkfParams{});
  ASSERT_EQ(off.initialize(0.0, paper_initial_state(), initial_covariance(0.05, 0.2)),
            EkfStatus::kOk);
  EXPECT_EQ(off.update_angular_rate(0.001, Vector3d::Zero()), EkfStatus::kDisabled);
  EkfParams with_rate;
  with_rate.use_angular_rate = true;
  Ekf on(m, with_rate);
  ASSERT_EQ(on.initialize(0.0, paper_initial_state(), initial_covariance(0.05, 0.2)),
            EkfStatus::kOk);
  const double before = on.covariance().block(5, 5, 5, 5).trace();
  EXPECT_EQ(on.update_angular_rate(0.0, Vector3d::Zero()), EkfStatus::kOk);  // at rest: w = 0
  EXPECT_LT(on.covariance().block(5, 5, 5, 5).trace(), before);
  EXPECT_EQ(on.counters().angular_rate_updates, 1u);
}

TEST(Ekf, StepsDoNotAllocate) {
  Scenario s = converged(16);
  Ekf& ekf = s.ekf();
  const double t = ekf.time_s();
  const Vector10d truth = s.truth();
  const Eigen::Quaterniond q = sensors::attitude_quaternion(s.model(), truth.head<5>());
  const Vector3d v = sensors::velocity_world<double>(s.model(), truth);
  const Vector6d u = commanded_wrench(t);
  testing::AllocationGuard guard;
  ekf.hold_input(u);
  ekf.update_orientation(t + 0.0003, q);
  ekf.update_velocity(t + 0.0011, v);
  ekf.predict_to(t + 0.002, u);
  ekf.predict_to(t + 0.0101, u);  // several sub-steps
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(EkfParamsValidation, RejectsBadValuesNamingTheField) {
  EkfParams p;
  p.velocity_noise_mps = 0.0;
  EXPECT_NE(validate(p).find("velocity_noise_mps"), std::string::npos);
  p = EkfParams{};
  p.process_noise_qdot = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(validate(p).find("process_noise_qdot"), std::string::npos);
  p = EkfParams{};
  p.max_consecutive_gated = 0;
  EXPECT_NE(validate(p).find("max_consecutive_gated"), std::string::npos);
  EXPECT_THROW(Ekf(model::PendulumModel(model::PendulumParams{}), p), std::invalid_argument);
  EXPECT_TRUE(validate(EkfParams{}).empty());
}

}  // namespace
}  // namespace pendant::estimation
