// The calibration solver on exact synthetic observations with known noise.
#include "palace/calib/stereo_calibration.hpp"

#include <gtest/gtest.h>

#include <random>

namespace palace::calib {
namespace {

struct TruthRig {
  camera::CahvorIntrinsics left{521.0, 519.5, 323.0, 237.5, 0, 0, 0, -0.11, 0.025};
  camera::CahvorIntrinsics right{524.0, 522.0, 316.5, 243.0, 0, 0, 0, -0.09, 0.015};
  RigidTransform T_left_from_right{RotY(DegToRad(0.8)) * RotX(DegToRad(-0.4)),
                                   {0.30, 0.004, -0.002}};
};

// Board poses spread over the image, tilted up to ~35° about varied axes, 0.55–1.1 m away,
// kept only when every feature is in both images.
std::vector<RigidTransform> Poses(const TruthRig& rig, const BoardSpec& board, int n,
                                  std::mt19937& rng) {
  const auto left = camera::CahvorModel::FromIntrinsics(rig.left, {}, {640, 480});
  const auto right =
      camera::CahvorModel::FromIntrinsics(rig.right, rig.T_left_from_right, {640, 480});
  std::uniform_real_distribution<double> tilt(-0.6, 0.6), spin(-0.3, 0.3), dist(0.55, 1.1),
      off(-0.35, 0.35);
  std::vector<RigidTransform> poses;
  const Eigen::Vector3d half((board.cols - 1) * board.spacing_m / 2,
                             (board.rows - 1) * board.spacing_m / 2, 0);
  while (static_cast<int>(poses.size()) < n) {
    // One draw a statement, in the order x86-64 builds of one expression drew them: the order
    // of a call's arguments is the compiler's, and differs on aarch64.
    const double spin_rad = spin(rng), tilt_y_rad = tilt(rng), tilt_x_rad = tilt(rng);
    RigidTransform T;
    T.R = RotX(tilt_x_rad) * RotY(tilt_y_rad) * RotZ(spin_rad);
    const double z = dist(rng);
    const double off_y = off(rng), off_x = off(rng);
    T.t = Eigen::Vector3d(off_x * z + 0.15, off_y * z * 0.75, z) - T.R * half;
    bool inside = true;
    for (const auto& pb : BoardPoints(board)) {
      Eigen::Vector2d q;
      for (const auto* m : {&left, &right}) {
        if (!m->Project(T * pb, &q) || q.x() < 10 || q.y() < 10 || q.x() > 629 || q.y() > 469) {
          inside = false;
        }
      }
    }
    if (inside) poses.push_back(T);
  }
  return poses;
}

// Two draws, y first (as x86-64 builds of one expression drew them; see Poses).
Eigen::Vector2d Noise2(std::normal_distribution<double>& noise, std::mt19937& rng) {
  const double y = noise(rng), x = noise(rng);
  return {x, y};
}

StereoObservations Observe(const TruthRig& rig, const BoardSpec& board,
                           const std::vector<RigidTransform>& poses, double sigma_px,
                           std::mt19937& rng) {
  const auto left = camera::CahvorModel::FromIntrinsics(rig.left, {}, {640, 480});
  const auto right =
      camera::CahvorModel::FromIntrinsics(rig.right, rig.T_left_from_right, {640, 480});
  std::normal_distribution<double> noise(0.0, sigma_px);
  StereoObservations obs{board, {640, 480}, {}};
  for (const auto& T : poses) {
    StereoView v;
    v.left_px.emplace();
    v.right_px.emplace();
    for (const auto& pb : BoardPoints(board)) {
      Eigen::Vector2d q;
      left.Project(T * pb, &q);
      v.left_px->push_back(q + Noise2(noise, rng));
      right.Project(T * pb, &q);
      v.right_px->push_back(q + Noise2(noise, rng));
    }
    obs.views.push_back(std::move(v));
  }
  return obs;
}

BoardSpec Board() {
  return *ParseBoardSpec("chess:10x7:0.04");
}

TEST(StereoCalibration, RecoversTheRigFromNoisyObservations) {
  // 0.2 px RMS centroid noise: a 2D error of RMS length 0.2 px, σ = 0.2/√2 per axis.
  std::mt19937 rng(42);
  const TruthRig rig;
  const BoardSpec board = Board();
  const auto obs = Observe(rig, board, Poses(rig, board, 20, rng), 0.2 / std::sqrt(2.0), rng);
  auto r = CalibrateStereo(obs);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_LE(r->rms_px, 0.25);
  EXPECT_NEAR(r->rms_px, 0.2, 0.02);
  for (const auto& [got, truth] : {std::pair{r->left_camera.intrinsics, rig.left},
                                   std::pair{r->right_camera.intrinsics, rig.right}}) {
    EXPECT_NEAR(got.fx_px, truth.fx_px, 1e-3 * truth.fx_px);
    EXPECT_NEAR(got.fy_px, truth.fy_px, 1e-3 * truth.fy_px);
    EXPECT_NEAR(got.cx_px, truth.cx_px, 0.5);
    EXPECT_NEAR(got.cy_px, truth.cy_px, 0.5);
    EXPECT_NEAR(got.r1, truth.r1, 0.01);
  }
  EXPECT_NEAR(r->baseline_m, rig.T_left_from_right.t.norm(), 1e-3);
  EXPECT_EQ(r->outliers_dropped, 0);
  // The reported 1-σ uncertainties are honest: the truth lies within 4 σ.
  EXPECT_LT(std::abs(r->left_camera.intrinsics.fx_px - rig.left.fx_px),
            4 * r->left_camera.intrinsics_sigma_px(0));
  EXPECT_LT(std::abs(r->baseline_m - rig.T_left_from_right.t.norm()), 4 * r->baseline_sigma_m);
  // Output models: left at the rig origin, right at the baseline.
  EXPECT_LT(r->left.C().norm(), 1e-12);
  EXPECT_NEAR((r->right.C() - rig.T_left_from_right.t).norm(), 0, 1e-3);
}

TEST(StereoCalibration, DropsGrossOutliers) {
  std::mt19937 rng(5);
  const TruthRig rig;
  const BoardSpec board = Board();
  auto obs = Observe(rig, board, Poses(rig, board, 12, rng), 0.1, rng);
  (*obs.views[3].left_px)[7] += Eigen::Vector2d(6.0, -4.0);
  (*obs.views[8].right_px)[20] += Eigen::Vector2d(-9.0, 3.0);
  auto r = CalibrateStereo(obs);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->outliers_dropped, 2);
  EXPECT_LT(r->rms_px, 0.2);
  int flagged = 0;
  for (const auto& res : r->residuals)
    flagged += res.outlier;
  EXPECT_EQ(flagged, 2);
}

TEST(StereoCalibration, RefusesTooFewViews) {
  std::mt19937 rng(1);
  const TruthRig rig;
  const BoardSpec board = Board();
  auto obs = Observe(rig, board, Poses(rig, board, 5, rng), 0.1, rng);
  for (int i = 0; i < 3; ++i)
    obs.views[static_cast<std::size_t>(i)].right_px.reset();
  auto r = CalibrateStereo(obs);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInsufficientData);
  EXPECT_NE(r.error().message.find("both images of 2 view"), std::string::npos);
}

TEST(StereoCalibration, RefusesDegenerateParallelBoards) {
  std::mt19937 rng(2);
  const TruthRig rig;
  const BoardSpec board = Board();
  std::vector<RigidTransform> poses;
  for (int i = 0; i < 6; ++i) {
    poses.push_back(
        {Eigen::Matrix3d::Identity(), {-0.1 + 0.03 * i, -0.1 + 0.01 * i, 0.8 + 0.02 * i}});
  }
  auto r = CalibrateStereo(Observe(rig, board, poses, 0.1, rng));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("degenerate"), std::string::npos) << r.error().message;
}

TEST(StereoCalibration, RejectsInconsistentObservations) {
  std::mt19937 rng(3);
  const TruthRig rig;
  const BoardSpec board = Board();
  auto obs = Observe(rig, board, Poses(rig, board, 4, rng), 0.1, rng);
  obs.views[1].left_px->pop_back();
  auto r = CalibrateStereo(obs);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
}

TEST(DotCentroidBias, ZeroFaceOnAtTheCentreAndGrowsWithTilt) {
  const camera::CahvorIntrinsics k{500, 500, 320, 240, 0, 0, 0, 0, 0};
  const Eigen::Vector3d centre(0, 0, 0);
  RigidTransform face_on{Eigen::Matrix3d::Identity(), {0, 0, 1}};
  EXPECT_LT(DotCentroidBias(k, face_on, centre, 0.01).norm(), 1e-9);
  RigidTransform tilted{RotY(DegToRad(45)), {0.2, 0, 0.8}};
  const double b = DotCentroidBias(k, tilted, centre, 0.01).norm();
  EXPECT_GT(b, 0.005);
  EXPECT_LT(b, 0.5);
}

}  // namespace
}  // namespace palace::calib

namespace palace::calib {
namespace {

TEST(StereoCalibration, FitsTheDistortionAxisWhenAsked) {
  // A lens whose distortion axis is tilted 0.5° from the optical axis (O ≠ A).
  std::mt19937 rng(21);
  TruthRig rig;
  rig.left.alpha_rad = DegToRad(0.5);
  rig.left.beta_rad = DegToRad(-0.3);
  const BoardSpec board = Board();
  const auto obs = Observe(rig, board, Poses(rig, board, 30, rng), 0.05, rng);
  CalibrationOptions options;
  options.fit_optical_axis = true;
  auto r = CalibrateStereo(obs, options);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_LT(r->rms_px, 0.075);  // noise σ 0.05 px per axis: 0.071 px RMS length
  EXPECT_NEAR(r->left_camera.intrinsics.alpha_rad, rig.left.alpha_rad, DegToRad(0.2));
  EXPECT_NEAR(r->left_camera.intrinsics.beta_rad, rig.left.beta_rad, DegToRad(0.2));
  // Without the axis the same data fits measurably worse.
  auto fixed = CalibrateStereo(obs);
  ASSERT_TRUE(fixed);
  EXPECT_GT(fixed->rms_px, r->rms_px);
}

}  // namespace
}  // namespace palace::calib
