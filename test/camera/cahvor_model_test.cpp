#include "palace/camera/cahvor_model.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "support/numeric_jacobian.hpp"

namespace palace::camera {
namespace {

// A 640×480 camera with mild barrel distortion and a slightly tilted distortion axis,
// posed arbitrarily in its frame.
CahvorModel TestModel(double r1 = -0.12, double r2 = 0.03) {
  CahvorIntrinsics in;
  in.fx_px = 520.0;
  in.fy_px = 518.5;
  in.cx_px = 322.3;
  in.cy_px = 241.7;
  in.alpha_rad = 0.004;
  in.beta_rad = -0.003;
  in.r0 = 0.002;
  in.r1 = r1;
  in.r2 = r2;
  RigidTransform T;
  T.R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -1.0, 0.4).normalized())).toRotationMatrix();
  T.t = Eigen::Vector3d(0.5, -1.2, 3.0);
  return CahvorModel::FromIntrinsics(in, T, {640, 480});
}

TEST(CahvorModel, ProjectUnprojectRoundTripOverTheImage) {
  const CahvorModel m = TestModel();
  ASSERT_TRUE(m.Validate());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 639.5), v(-0.5, 479.5), range(0.5, 80.0);
  for (int i = 0; i < 10000; ++i) {
    const double v_px = v(rng), u_px = u(rng);  // in this order on every CPU (not one call's)
    const Eigen::Vector2d q(u_px, v_px);
    Ray ray;
    ASSERT_TRUE(m.Unproject(q, &ray)) << q.transpose();
    EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-14);
    EXPECT_EQ(ray.origin, m.C());
    Eigen::Vector2d q2;
    ASSERT_TRUE(m.Project(ray.origin + range(rng) * ray.direction, &q2));
    EXPECT_LT((q2 - q).norm(), 1e-9) << q.transpose();
  }
}

TEST(CahvorModel, ProjectionJacobianMatchesNumeric) {
  const CahvorModel m = TestModel();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), range(1.0, 30.0);
  for (int i = 0; i < 200; ++i) {
    Ray ray;
    ASSERT_TRUE(m.Unproject({u(rng), v(rng)}, &ray));
    const Eigen::Vector3d p = ray.origin + range(rng) * ray.direction;
    Eigen::Vector2d q;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(m.Project(p, &q, &J));
    const auto numeric = test::NumericJacobian<2, 3>(
        [&](const Eigen::Vector3d& x) {
          Eigen::Vector2d y;
          m.Project(x, &y);
          return y;
        },
        p, 1e-5);
    EXPECT_LT((J - numeric).norm(), 1e-6 * J.norm()) << "J\n" << J << "\nnumeric\n" << numeric;
  }
}

TEST(CahvorModel, UnprojectionJacobianMatchesNumeric) {
  const CahvorModel m = TestModel();
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(320, 240), Eigen::Vector2d(5, 7),
                                   Eigen::Vector2d(630, 470), Eigen::Vector2d(100, 400)}) {
    Ray ray;
    Eigen::Matrix<double, 3, 2> J;
    ASSERT_TRUE(m.Unproject(q, &ray, &J));
    const auto numeric = test::NumericJacobian<3, 2>(
        [&](const Eigen::Vector2d& x) {
          Ray r;
          m.Unproject(x, &r);
          return Eigen::Vector3d(r.direction);
        },
        q, 1e-3);
    EXPECT_LT((J - numeric).norm(), 1e-7) << "J\n" << J << "\nnumeric\n" << numeric;
  }
}

TEST(CahvorModel, IntrinsicsRoundTrip) {
  const CahvorModel m = TestModel();
  auto back = m.ToIntrinsics();
  ASSERT_TRUE(back) << back.error().message;
  const CahvorModel again = CahvorModel::FromIntrinsics(back->first, back->second, m.size());
  EXPECT_NEAR(back->first.fx_px, 520.0, 1e-9);
  EXPECT_NEAR(back->first.fy_px, 518.5, 1e-9);
  EXPECT_NEAR(back->first.cx_px, 322.3, 1e-9);
  EXPECT_NEAR(back->first.cy_px, 241.7, 1e-9);
  EXPECT_NEAR(back->first.alpha_rad, 0.004, 1e-12);
  EXPECT_NEAR(back->first.beta_rad, -0.003, 1e-12);
  EXPECT_LT((again.H() - m.H()).norm(), 1e-9);
  EXPECT_LT((again.V() - m.V()).norm(), 1e-9);
  EXPECT_LT((again.O() - m.O()).norm(), 1e-12);
}

TEST(CahvorModel, ZeroDistortionEqualsCahv) {
  const CahvorModel m = TestModel(0.0, 0.0);
  const CahvorModel plain(m.cahv(), m.A(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d p = m.C() + 10.0 * m.A() + Eigen::Vector3d(1.0, -2.0, 0.5);
  Eigen::Vector2d q1, q2;
  ASSERT_TRUE(plain.Project(p, &q1));
  ASSERT_TRUE(m.cahv().Project(p, &q2));
  EXPECT_LT((q1 - q2).norm(), 1e-12);
}

TEST(CahvorModel, PointsBehindTheCameraDoNotProject) {
  const CahvorModel m = TestModel();
  Eigen::Vector2d q;
  EXPECT_FALSE(m.Project(m.C() - 5.0 * m.A(), &q));
  EXPECT_FALSE(m.Project(m.C(), &q));
}

TEST(CahvorModel, PixelsBeyondTheDistortionFoldDoNotUnproject) {
  // Strong barrel distortion: g(k) = k (1 − 0.5 k²) peaks at k = 0.816 (g = 0.544).
  CahvorIntrinsics in{500, 500, 320, 240, 0, 0, 0, -0.5, 0};
  const CahvorModel m = CahvorModel::FromIntrinsics(in, {}, {640, 480});
  Ray ray;
  EXPECT_TRUE(m.Unproject({320 + 500 * 0.5, 240}, &ray));
  EXPECT_FALSE(m.Unproject({320 + 500 * 0.6, 240}, &ray));
}

TEST(CahvorModel, ValidateNamesTheProblem) {
  const CahvorModel good = TestModel();
  CahvorModel bad_o(good.cahv(), Eigen::Vector3d(0, 0, 2), good.R());
  ASSERT_FALSE(bad_o.Validate());
  EXPECT_NE(bad_o.Validate().error().message.find("O must be a unit vector"), std::string::npos);
  CahvorModel backwards(good.cahv(), -good.A(), good.R());
  EXPECT_FALSE(backwards.Validate());
  CahvorModel nan_r(good.cahv(), good.O(), Eigen::Vector3d(NAN, 0, 0));
  EXPECT_FALSE(nan_r.Validate());
}

// mrcal's published LENSMODEL_CAHVOR regression vectors (test-projections.py).
TEST(SharedDataCahvor, MatchesMrcalPublishedProjections) {
  std::ifstream in(std::string(PALACE_SHARED_DATA_DIR) +
                   "/cahvor/mrcal_cahvor_projection_regression.json");
  ASSERT_TRUE(in) << "missing ../shared/data/cahvor";
  const auto j = nlohmann::json::parse(in);
  const auto& k = j["mrcal_intrinsics_LENSMODEL_CAHVOR"];
  CahvorIntrinsics in9;
  const char* keys[] = {"fx", "fy", "cx", "cy", "alpha", "beta", "r0", "r1", "r2"};
  double values[9];
  for (int i = 0; i < 9; ++i)
    values[i] = k[keys[i]].get<double>();
  in9 = CahvorIntrinsics::FromArray(values);
  const CahvorModel m = CahvorModel::FromIntrinsics(in9, {});
  for (std::size_t i = 0; i < j["points_camera_frame"].size(); ++i) {
    const auto& p = j["points_camera_frame"][i];
    const auto& e = j["expected_pixels"][i];
    Eigen::Vector2d q;
    ASSERT_TRUE(
        m.Project(Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()), &q));
    EXPECT_NEAR(q.x(), e[0].get<double>(), 1e-6);
    EXPECT_NEAR(q.y(), e[1].get<double>(), 1e-6);
  }
}

// Point → pixel pairs for a VW Navcam-like and a Curiosity Navcam CAHVOR model.
TEST(SharedDataCahvor, MatchesDerivedNavcamProjections) {
  std::ifstream in(std::string(PALACE_SHARED_DATA_DIR) +
                   "/cahvor/DERIVED_cahvor_projections_vw_and_msl_models.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  int checked = 0;
  for (const auto& [name, entry] : j["models"].items()) {
    const auto& mj = entry["model"];
    auto v3 = [&](const char* key) {
      return Eigen::Vector3d(mj[key][0].get<double>(), mj[key][1].get<double>(),
                             mj[key][2].get<double>());
    };
    const CahvorModel m(CahvModel(v3("C"), v3("A"), v3("H"), v3("V")), v3("O"), v3("R"));
    for (const auto& c : entry["cases"]) {
      Eigen::Vector2d q;
      const auto& x = c["xyz"];
      ASSERT_TRUE(m.Project(
          Eigen::Vector3d(x[0].get<double>(), x[1].get<double>(), x[2].get<double>()), &q))
          << name;
      EXPECT_NEAR(q.x(), c["pixel_cahvor"][0].get<double>(), 1e-5) << name;
      EXPECT_NEAR(q.y(), c["pixel_cahvor"][1].get<double>(), 1e-5) << name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 24);
}

}  // namespace
}  // namespace palace::camera
