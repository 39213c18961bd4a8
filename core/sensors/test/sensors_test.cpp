// Measurement models against hand-derived kinematics at q = 0, SO(3) helpers against identities,
// and the simulator's timing, noise statistics, determinism and dropouts against its specification.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "pendant/sensors/measurement_models.hpp"
#include "pendant/sensors/sensor_config.hpp"
#include "pendant/sensors/sensor_simulator.hpp"

namespace pendant::sensors {
namespace {

const model::PendulumParams kPaper{};  // L1 = L2 = 0.75 m (paper, section V-A)

Vector10d state(const Vector5d& q, const Vector5d& qd) {
  Vector10d x;
  x << q, qd;
  return x;
}

TEST(MeasurementModels, HangingLevelIsIdentityOrientation) {
  const model::PendulumModel m(kPaper);
  EXPECT_TRUE(attitude<double>(m, Vector5d::Zero()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  const Eigen::Quaterniond q = attitude_quaternion(m, Vector5d::Zero());
  EXPECT_NEAR(q.w(), 1.0, 1e-12);
}

TEST(MeasurementModels, VelocityAtRestPoseMatchesRigidBodyKinematics) {
  const model::PendulumModel m(kPaper);
  const double length = kPaper.link1_m + kPaper.link2_m;
  // q1dot = 1 rad/s about world x, centre of mass at (0, 0, -L): v = w x r = (0, L, 0).
  Vector5d qd = Vector5d::Zero();
  qd(0) = 1.0;
  Vector3d v = velocity_world<double>(m, state(Vector5d::Zero(), qd));
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(v.y(), length, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
  EXPECT_TRUE(angular_rate_body<double>(m, state(Vector5d::Zero(), qd))
                  .isApprox(Vector3d(1.0, 0.0, 0.0), 1e-12));
  // q5dot = 1 rad/s about y at joint 2, centre of mass L2 below: v = y x (-L2 z) = (-L2, 0, 0).
  qd.setZero();
  qd(4) = 1.0;
  v = velocity_world<double>(m, state(Vector5d::Zero(), qd));
  EXPECT_NEAR(v.x(), -kPaper.link2_m, 1e-12);
  EXPECT_NEAR(v.y(), 0.0, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
  // q3dot spins the whole pendulum about the vertical through the centre of mass: no velocity.
  qd.setZero();
  qd(2) = 1.0;
  EXPECT_LT(velocity_world<double>(m, state(Vector5d::Zero(), qd)).norm(), 1e-12);
}

TEST(Rotations, LogInvertsExpAndIgnoresQuaternionSign) {
  const Vector3d w(0.3, -1.2, 0.7);
  const Eigen::Matrix3d r = rotation_exp(w);
  EXPECT_TRUE(rotation_log(r).isApprox(w, 1e-12));
  const Eigen::Quaterniond q(r);
  const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_TRUE(rotation_log(minus_q).isApprox(w, 1e-12));
  // Near pi the vector keeps angle <= pi (wrap): 3.1 rad and its complement are the same rotation.
  const Vector3d near_pi = Vector3d::UnitZ() * (std::numbers::pi + 0.05);
  const Vector3d wrapped = rotation_log(rotation_exp(near_pi));
  EXPECT_NEAR(wrapped.norm(), std::numbers::pi - 0.05, 1e-9);
  EXPECT_LT(wrapped.z(), 0.0);
  EXPECT_LT(rotation_log(Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(Rotations, CanonicalQuaternionHasNonNegativeW) {
  const Eigen::Matrix3d r = rotation_exp(Vector3d(0.0, 0.0, 3.0));
  const Eigen::Quaterniond q = canonical_quaternion(r);
  EXPECT_GE(q.w(), 0.0);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(r, 1e-12));
}

/// Drives a simulator over [0, duration) stepping exactly to every sample instant.
struct Recording {
  std::vector<OrientationSample> orientation;
  std::vector<VelocitySample> velocity;
  std::vector<AngularRateSample> rate;
};
Recording record(SensorSimulator& sim, const Vector10d& x, double duration_s) {
  Recording rec;
  for (double t = sim.next_sample_time_s(); t < duration_s; t = sim.next_sample_time_s()) {
    const SensorOutput out = sim.sample(t, x);
    if (out.orientation) rec.orientation.push_back(*out.orientation);
    if (out.velocity) rec.velocity.push_back(*out.velocity);
    if (out.angular_rate) rec.rate.push_back(*out.angular_rate);
  }
  return rec;
}

TEST(SensorSimulator, PublishesAtItsRatesWithBoundedJitter) {
  const model::PendulumModel m(kPaper);
  SensorParams p;
  p.angular_rate_rate_hz = 200.0;
  SensorSimulator sim(m, p, 7);
  const Recording rec = record(sim, Vector10d::Zero(), 10.0);
  EXPECT_EQ(rec.orientation.size(), 5000u);  // 500 Hz over 10 s
  EXPECT_EQ(rec.velocity.size(), 1000u);     // 100 Hz
  EXPECT_EQ(rec.rate.size(), 2000u);         // 200 Hz
  double max_dev = 0.0;
  for (std::size_t k = 0; k < rec.velocity.size(); ++k) {
    const double dev = rec.velocity[k].t_s - 0.01 * static_cast<double>(k);
    EXPECT_GE(dev, 0.0);
    EXPECT_LT(dev, p.jitter_s);
    max_dev = std::max(max_dev, dev);
  }
  EXPECT_GT(max_dev, 0.5 * p.jitter_s);  // jitter is really applied
  EXPECT_EQ(sim.counters().missed[0], 0u);
}

TEST(SensorSimulator, NoiseHasTheConfiguredStandardDeviation) {
  const model::PendulumModel m(kPaper);
  SensorParams p;
  SensorSimulator sim(m, p, 11);
  Vector5d q;
  q << 0.15, 0.2, 0.2, 0.05, -0.05;
  Vector5d qd;
  qd << 0.3, -0.2, 0.1, 0.5, 0.4;
  const Vector10d x = state(q, qd);
  const Recording rec = record(sim, x, 10.0);
  const Eigen::Matrix3d r_true = attitude<double>(m, q);
  const Vector3d v_true = velocity_world<double>(m, x);
  double sum_sq_rot = 0.0;
  for (const auto& s : rec.orientation) {
    EXPECT_GE(s.q_world_body.w(), 0.0);
    sum_sq_rot +=
        rotation_log(Eigen::Matrix3d(r_true.transpose() * s.q_world_body.toRotationMatrix()))
            .squaredNorm();
  }
  double sum_sq_vel = 0.0;
  for (const auto& s : rec.velocity) sum_sq_vel += (s.v_world_mps - v_true).squaredNorm();
  // 15000 and 3000 squared normals: relative standard error of the std 0.6 % and 1.3 %; allow 5 %.
  const double std_rot =
      std::sqrt(sum_sq_rot / (3.0 * static_cast<double>(rec.orientation.size())));
  const double std_vel = std::sqrt(sum_sq_vel / (3.0 * static_cast<double>(rec.velocity.size())));
  EXPECT_NEAR(std_rot, p.orientation_noise_rad, 0.05 * p.orientation_noise_rad);
  EXPECT_NEAR(std_vel, p.velocity_noise_mps, 0.05 * p.velocity_noise_mps);
}

TEST(SensorSimulator, DeterministicForASeed) {
  const model::PendulumModel m(kPaper);
  SensorSimulator a(m, SensorParams{}, 3), b(m, SensorParams{}, 3), c(m, SensorParams{}, 4);
  const Recording ra = record(a, Vector10d::Zero(), 0.5), rb = record(b, Vector10d::Zero(), 0.5),
                  rc = record(c, Vector10d::Zero(), 0.5);
  ASSERT_EQ(ra.velocity.size(), rb.velocity.size());
  for (std::size_t k = 0; k < ra.velocity.size(); ++k) {
    EXPECT_EQ(ra.velocity[k].t_s, rb.velocity[k].t_s);
    EXPECT_EQ(ra.velocity[k].v_world_mps, rb.velocity[k].v_world_mps);
  }
  EXPECT_NE(ra.velocity[3].v_world_mps, rc.velocity[3].v_world_mps);
}

TEST(SensorSimulator, DropoutsAndDisabledSensors) {
  const model::PendulumModel m(kPaper);
  SensorParams p;
  p.dropout_probability = 0.2;
  SensorSimulator sim(m, p, 5);
  const Recording rec = record(sim, Vector10d::Zero(), 10.0);
  // Binomial(5000, 0.8): std 28; allow 4.5 std.
  EXPECT_NEAR(static_cast<double>(rec.orientation.size()), 4000.0, 130.0);
  EXPECT_EQ(sim.counters().dropped[0] + sim.counters().published[0], 5000u);

  SensorSimulator quiet(m, SensorParams{}, 5);
  quiet.set_enabled(Sensor::kVelocity, false);
  EXPECT_TRUE(record(quiet, Vector10d::Zero(), 1.0).velocity.empty());
  quiet.set_enabled(Sensor::kVelocity, true);
  const Recording resumed = record(quiet, Vector10d::Zero(), 2.0);
  EXPECT_EQ(resumed.velocity.size(), 100u);   // back on its 100 Hz grid, (1 s, 2 s)
  EXPECT_EQ(quiet.counters().missed[1], 0u);  // the silent period is not "missed"
}

TEST(SensorSimulator, CoarseCallerGetsSamplesOnItsGrid) {
  const model::PendulumModel m(kPaper);
  SensorSimulator sim(m, SensorParams{}, 9);
  int orientation = 0;
  for (int k = 0; k < 1000; ++k) {  // 1 kHz caller, 1 s
    if (sim.sample(0.001 * k, Vector10d::Zero()).orientation) ++orientation;
  }
  EXPECT_EQ(orientation, 500);
}

TEST(SensorParamsValidation, RejectsBadValuesWithFieldAndValue) {
  SensorParams p;
  p.velocity_rate_hz = -1.0;
  EXPECT_NE(validate(p).find("velocity_rate_hz"), std::string::npos);
  p = SensorParams{};
  p.jitter_s = 0.01;  // longer than the 2 ms orientation period
  EXPECT_NE(validate(p).find("jitter_s"), std::string::npos);
  EXPECT_THROW(SensorSimulator(model::PendulumModel(kPaper), p, 1), std::invalid_argument);
  EXPECT_TRUE(validate(SensorParams{}).empty());
}

TEST(SensorConfig, LoadsAndNamesFileFieldValue) {
  const auto root = config::ConfigNode::parse("sensors: {velocity_rate_hz: 50, jitter_s: 0.0001}",
                                              "sensors.yaml");
  const SensorParams p = load_sensor_params(root.child("sensors"));
  EXPECT_EQ(p.velocity_rate_hz, 50.0);
  EXPECT_EQ(p.orientation_rate_hz, 500.0);
  const auto bad = config::ConfigNode::parse("sensors: {dropout_probability: 1.5}", "s.yaml");
  try {
    load_sensor_params(bad.child("sensors"));
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("dropout_probability"), std::string::npos) << what;
    EXPECT_NE(what.find("1.5"), std::string::npos) << what;
  }
  const auto unknown = config::ConfigNode::parse("sensors: {speed: 3}", "s.yaml");
  EXPECT_THROW(load_sensor_params(unknown.child("sensors")), config::ConfigError);
}

}  // namespace
}  // namespace pendant::sensors
