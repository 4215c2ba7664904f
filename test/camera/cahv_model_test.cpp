#include "palace/camera/cahv_model.hpp"

#include <gtest/gtest.h>

#include "palace/core/frames.hpp"

namespace palace::camera {
namespace {

TEST(CahvModel, PinholeMatchesEquations22And23) {
  const CahvModel m = CahvModel::FromPinhole(500, 480, 320, 240, Eigen::Matrix3d::Identity(),
                                             Eigen::Vector3d::Zero(), {640, 480});
  ASSERT_TRUE(m.Validate());
  Eigen::Vector2d q;
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(m.Project({1, -2, 10}, &q, &J));
  EXPECT_NEAR(q.x(), 320 + 500 * 0.1, 1e-12);
  EXPECT_NEAR(q.y(), 240 - 480 * 0.2, 1e-12);
  EXPECT_NEAR(J(0, 0), 50.0, 1e-12);
  EXPECT_NEAR(J(0, 2), -500 * 1.0 / 100.0, 1e-12);
  const CahvInternals in = m.Internals();
  EXPECT_NEAR(in.hs_px, 500, 1e-12);
  EXPECT_NEAR(in.vs_px, 480, 1e-12);
  EXPECT_NEAR(in.hc_px, 320, 1e-12);
  EXPECT_NEAR(in.vc_px, 240, 1e-12);
  EXPECT_NEAR(in.theta_rad, -kPi / 2, 1e-12);
}

TEST(CahvModel, UnprojectGivesTheRayThroughThePixel) {
  const Eigen::Matrix3d R = RotZ(0.4) * RotX(-1.2);
  const CahvModel m = CahvModel::FromPinhole(700, 700, 300, 200, R, {1, 2, 3});
  Ray ray;
  ASSERT_TRUE(m.Unproject({300, 200}, &ray));
  EXPECT_LT((ray.direction - m.A()).norm(), 1e-12);
  EXPECT_LT((ray.origin - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  ASSERT_TRUE(m.Unproject({12.5, 380}, &ray));
  Eigen::Vector2d q;
  ASSERT_TRUE(m.Project(ray.origin + 4.2 * ray.direction, &q));
  EXPECT_LT((q - Eigen::Vector2d(12.5, 380)).norm(), 1e-10);
}

TEST(CahvModel, ValidateRejectsDegenerateVectors) {
  EXPECT_FALSE(CahvModel({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {2, 0, 0}).Validate());
  EXPECT_FALSE(CahvModel({0, 0, 0}, {0, 0, 3}, {1, 0, 0}, {0, 1, 0}).Validate());
  EXPECT_FALSE(CahvModel({NAN, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}).Validate());
}

}  // namespace
}  // namespace palace::camera
