#include "pendant/ingest/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pendant::ingest {
namespace {

const Eigen::Matrix3d kFlip = Eigen::Vector3d(1, -1, -1).asDiagonal();

TEST(Frames, QuaternionMapEqualsConjugationByRxPi) {
  // R_WB = F R_NED_FRD F for any rotation; check the quaternion shortcut against the matrices.
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond q_fc = Eigen::Quaterniond::UnitRandom();
    const Eigen::Matrix3d expected = kFlip * q_fc.toRotationMatrix() * kFlip;
    EXPECT_TRUE(attitude_fc_to_model(q_fc).toRotationMatrix().isApprox(expected, 1e-12));
  }
}

TEST(Frames, HeadingEastIsMinusNinetyDegreesAboutUp) {
  // NED yaw +90 deg (nose east, rotation about down) is a -90 deg rotation about the model's z
  // (up).
  const Eigen::Quaterniond east(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::AngleAxisd model(attitude_fc_to_model(east));
  EXPECT_NEAR(std::abs(model.angle()), M_PI / 2, 1e-12);
  EXPECT_NEAR(model.axis().z() * model.angle(), -M_PI / 2, 1e-12);
}

TEST(Frames, VectorsFlipYAndZAndMapsAreInvolutions) {
  const Eigen::Vector3d v_ned(1.0, 2.0, 3.0);                   // north, east, down
  EXPECT_EQ(flip_yz(v_ned), Eigen::Vector3d(1.0, -2.0, -3.0));  // x, y (west), z (up)
  EXPECT_EQ(flip_yz(flip_yz(v_ned)), v_ned);
  const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
  EXPECT_TRUE(attitude_model_to_fc(attitude_fc_to_model(q)).isApprox(q));
}

}  // namespace
}  // namespace pendant::ingest
