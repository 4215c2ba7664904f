#include "palace/camera/tsai_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "palace/camera/model_conversion.hpp"
#include "support/numeric_jacobian.hpp"

namespace palace::camera {
namespace {

TsaiModel TestTsai(double kappa) {
  TsaiModel t;
  t.fx_px = 536.0;
  t.fy_px = 536.0;
  t.skew_px = 0.0;
  t.cx_px = 342.3;
  t.cy_px = 235.6;
  t.kappa = kappa;
  t.T_camera_from_world.R = RotX(0.1) * RotY(-0.2) * RotZ(0.3);
  t.T_camera_from_world.t = Eigen::Vector3d(0.1, 0.2, 1.5);
  t.size = {640, 480};
  return t;
}

TEST(TsaiModel, DistortionFollowsTable21) {
  // A point on the optical axis lands on (cx, cy); off axis, Tsai's x_u = x_d (1 + κ r_d²).
  TsaiModel t = TestTsai(-0.25);
  t.T_camera_from_world = {};
  Eigen::Vector2d q;
  ASSERT_TRUE(t.Project({0, 0, 5}, &q));
  EXPECT_NEAR(q.x(), t.cx_px, 1e-12);
  EXPECT_NEAR(q.y(), t.cy_px, 1e-12);
  ASSERT_TRUE(t.Project({0.3, 0.4, 1.0}, &q));
  const double x_d = (q.x() - t.cx_px) / t.fx_px, y_d = (q.y() - t.cy_px) / t.fy_px;
  const double s = 1 + t.kappa * (x_d * x_d + y_d * y_d);
  EXPECT_NEAR(x_d * s, 0.3, 1e-12);
  EXPECT_NEAR(y_d * s, 0.4, 1e-12);
}

TEST(TsaiModel, RoundTripAndJacobians) {
  const TsaiModel t = TestTsai(-0.2);
  ASSERT_TRUE(t.Validate());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), range(0.3, 40);
  for (int i = 0; i < 2000; ++i) {
    const double v_px = v(rng), u_px = u(rng);  // in this order on every CPU (not one call's)
    const Eigen::Vector2d q(u_px, v_px);
    Ray ray;
    Eigen::Matrix<double, 3, 2> dv_dq;
    ASSERT_TRUE(t.Unproject(q, &ray, &dv_dq));
    const Eigen::Vector3d p = ray.origin + range(rng) * ray.direction;
    Eigen::Vector2d q2;
    Eigen::Matrix<double, 2, 3> dq_dp;
    ASSERT_TRUE(t.Project(p, &q2, &dq_dp));
    EXPECT_LT((q2 - q).norm(), 1e-9);
    if (i % 50 == 0) {
      const auto numeric = test::NumericJacobian<2, 3>(
          [&](const Eigen::Vector3d& x) {
            Eigen::Vector2d y;
            t.Project(x, &y);
            return y;
          },
          p, 1e-6);
      EXPECT_LT((dq_dp - numeric).norm(), 1e-5 * dq_dp.norm());
      const auto numeric_ray = test::NumericJacobian<3, 2>(
          [&](const Eigen::Vector2d& x) {
            Ray r;
            t.Unproject(x, &r);
            return Eigen::Vector3d(r.direction);
          },
          q, 1e-3);
      EXPECT_LT((dv_dq - numeric_ray).norm(), 1e-7);
    }
  }
}

TEST(TsaiModel, ValidateRejectsBadFields) {
  TsaiModel t = TestTsai(0.0);
  t.fx_px = -1;
  ASSERT_FALSE(t.Validate());
  EXPECT_NE(t.Validate().error().message.find("focal"), std::string::npos);
  t = TestTsai(NAN);
  ASSERT_FALSE(t.Validate());
  EXPECT_NE(t.Validate().error().message.find("kappa"), std::string::npos);
  t = TestTsai(0.0);
  t.T_camera_from_world.R(0, 0) = 2.0;
  EXPECT_FALSE(t.Validate());
}

// Thesis §2.1.1 steps 3–5: the CAHVOR model must reproduce the Tsai model's pixels.
class TsaiToCahvorTest : public ::testing::TestWithParam<double> {};

TEST_P(TsaiToCahvorTest, ProjectionsAgreeOverTheImage) {
  const TsaiModel t = TestTsai(GetParam());
  auto converted = TsaiToCahvor(t);
  ASSERT_TRUE(converted) << converted.error().message;
  const CahvorModel& m = converted->model;
  // Tsai's polynomial in the distorted radius and CAHVOR's in the undistorted angle differ in
  // form; a mild lens converts almost exactly, a strong one (κ = −0.25 at r = 0.75) to ~1 px.
  EXPECT_LT(converted->max_error_px, std::abs(GetParam()) <= 0.05 ? 0.02 : 1.5);
  double worst = 0;
  for (double u = 0; u < 640; u += 16) {
    for (double v = 0; v < 480; v += 16) {
      Ray ray;
      ASSERT_TRUE(t.Unproject({u, v}, &ray));
      Eigen::Vector2d q;
      ASSERT_TRUE(m.Project(ray.origin + 7.0 * ray.direction, &q));
      worst = std::max(worst, (q - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LE(worst, converted->max_error_px + 1e-9);
  if (GetParam() == 0.0) {
    EXPECT_LT(worst, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Kappas, TsaiToCahvorTest, ::testing::Values(0.0, -0.05, -0.25, 0.1));

TEST(TsaiToCahvor, RefusesAFoldingLensAndMissingSize) {
  TsaiModel t = TestTsai(-3.0);  // folds at r_d = 0.33, inside the corners (r ≈ 0.75)
  auto r = TsaiToCahvor(t);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("folds"), std::string::npos);
  t = TestTsai(-0.1);
  t.size = {};
  EXPECT_FALSE(TsaiToCahvor(t));
}

}  // namespace
}  // namespace palace::camera
