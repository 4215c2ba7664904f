#include "palace/core/frames.hpp"

#include <gtest/gtest.h>

#include <random>

namespace palace {
namespace {

bool IsRotation(const Eigen::Matrix3d& R) {
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12 &&
         std::abs(R.determinant() - 1) < 1e-12;
}

TEST(Frames, Equation211IsZyxEulerAndOrthonormal) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> a(-kPi, kPi), p(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const EulerAngles e{a(rng), p(rng), a(rng)};
    const Eigen::Matrix3d E = RInertialFromBody(e);
    ASSERT_TRUE(IsRotation(E));
    EXPECT_LT((E - RotZ(e.yaw_rad) * RotY(e.pitch_rad) * RotX(e.roll_rad)).norm(), 1e-12);
    const EulerAngles back = EulerFromRInertialFromBody(E);
    EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-9);
    EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-9);
    EXPECT_NEAR(back.yaw_rad, e.yaw_rad, 1e-9);
  }
}

TEST(Frames, Equation211PhysicalMeaning) {
  // Yaw 90°: body forward points east.
  const Eigen::Vector3d fwd = RInertialFromBody({0, 0, kPi / 2}) * Eigen::Vector3d::UnitX();
  EXPECT_LT((fwd - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  // Pitch up 10°: the nose rises, so body forward has a negative (up) NED z component.
  const Eigen::Vector3d nose = RInertialFromBody({0, DegToRad(10), 0}) * Eigen::Vector3d::UnitX();
  EXPECT_LT(nose.z(), 0);
  // Roll right 10°: the right wing drops (positive z, down).
  const Eigen::Vector3d wing = RInertialFromBody({DegToRad(10), 0, 0}) * Eigen::Vector3d::UnitY();
  EXPECT_GT(wing.z(), 0);
}

TEST(Frames, GimbalLockKeepsTheRotation) {
  const Eigen::Matrix3d E = RInertialFromBody({0.3, kPi / 2, 0.5});
  EXPECT_LT((RInertialFromBody(EulerFromRInertialFromBody(E)) - E).norm(), 1e-9);
}

TEST(Frames, Equation29CameraMount) {
  // θc = 0: the optical axis is the body's x axis; camera x is body y; camera y is body z.
  Eigen::Matrix3d R = RBodyFromCamera(0.0);
  ASSERT_TRUE(IsRotation(R));
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  // θc = −90°: looking straight down (+z body).
  R = RBodyFromCamera(DegToRad(-90));
  ASSERT_TRUE(IsRotation(R));
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  // θc = −30°: the optical axis is 30° below the body's x axis.
  const Eigen::Vector3d axis = RBodyFromCamera(DegToRad(-30)) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::atan2(axis.z(), axis.x()), DegToRad(30), 1e-12);
  // Eq. 2.10: Z_h = Y_c cos θc − Z_c sin θc.
  const double tc = DegToRad(-25);
  const Eigen::Vector3d p_c(0.3, -0.7, 4.0);
  EXPECT_NEAR((RBodyFromCamera(tc) * p_c).z(), p_c.y() * std::cos(tc) - p_c.z() * std::sin(tc),
              1e-12);
}

TEST(Frames, Equation213LaserGroundHeight) {
  // Eq. 2.13: the laser along the optical axis measures D_r; its inertial z component is
  // −D_r (sin θ cos θc + cos φ cos θ sin θc).
  const double Dr = 17.0, tc = DegToRad(-40);
  const EulerAngles e{DegToRad(4), DegToRad(-6), DegToRad(33)};
  const Eigen::Vector3d p_i =
      RInertialFromBody(e) * RBodyFromCamera(tc) * Eigen::Vector3d(0, 0, Dr);
  EXPECT_NEAR(p_i.z(),
              -Dr * (std::sin(e.pitch_rad) * std::cos(tc) +
                     std::cos(e.roll_rad) * std::cos(e.pitch_rad) * std::sin(tc)),
              1e-12);
}

TEST(Frames, RigidTransformComposition) {
  RigidTransform a{RotZ(0.3), {1, 2, 3}}, b{RotX(-0.2), {0.5, 0, -1}};
  const Eigen::Vector3d p(0.1, 0.2, 0.3);
  EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
  EXPECT_LT((a.Inverse() * (a * p) - p).norm(), 1e-12);
}

}  // namespace
}  // namespace palace
