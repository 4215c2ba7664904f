// Regression: calibration end to end on rendered dot-board images with exact truth
// (render → detect → calibrate), against requirements C1–C5 of docs/calibration.md.
#include <gtest/gtest.h>

#include <random>

#include "palace/calib/board_detector.hpp"
#include "palace/calib/stereo_calibration.hpp"
#include "palace/calib/synthetic_board.hpp"

namespace palace::calib {
namespace {

struct Rendered {
  SyntheticRig rig;
  BoardSpec board;
  StereoObservations observations;  // detected
  StereoObservations truth;         // exact projections of the dot centres
};

// Renders `views` stereo views with the given image noise and detects the board in each.
Rendered RenderAndDetect(const char* board, int views, double noise_dn, double blur_px,
                         std::uint32_t seed) {
  Rendered r;
  r.rig = DefaultSyntheticRig();
  r.board = *ParseBoardSpec(board);
  const auto poses = GenerateBoardPoses(r.rig, r.board, views, seed);
  auto left = BoardRenderer::Create(r.rig.left);
  auto right = BoardRenderer::Create(r.rig.right);
  EXPECT_TRUE(left && right);
  r.observations = {r.board, r.rig.left.size(), {}};
  r.truth = r.observations;
  BoardRenderOptions options;
  options.noise_sigma_dn = noise_dn;
  options.blur_sigma_px = blur_px;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    StereoView seen, exact;
    for (int side = 0; side < 2; ++side) {
      options.seed = seed * 1000 + static_cast<std::uint32_t>(2 * i + side);
      const auto& renderer = side == 0 ? *left : *right;
      auto image = renderer.Render(poses[i], r.board, options);
      EXPECT_TRUE(image);
      auto detection = DetectBoard(*image, r.board);
      (side == 0 ? seen.left_px : seen.right_px) =
          detection ? std::optional(detection->points_px) : std::nullopt;
      (side == 0 ? exact.left_px : exact.right_px) =
          ProjectBoardFeatures(renderer.model(), poses[i], r.board);
    }
    r.observations.views.push_back(seen);
    r.truth.views.push_back(exact);
  }
  // Boards deep in each image corner, seen by one camera only (thesis §2.1.1 step 1).
  for (int side = 0; side < 2; ++side) {
    const auto& renderer = side == 0 ? *left : *right;
    const auto corner_poses = GenerateCornerPoses(renderer.model(), r.board, seed + 17);
    EXPECT_EQ(corner_poses.size(), 4u);
    for (std::size_t i = 0; i < corner_poses.size(); ++i) {
      options.seed = seed * 1000 + 500 + static_cast<std::uint32_t>(4 * side + i);
      auto image = renderer.Render(corner_poses[i], r.board, options);
      EXPECT_TRUE(image);
      auto detection = DetectBoard(*image, r.board);
      EXPECT_TRUE(detection) << "corner view " << i << " of camera " << side;
      StereoView seen, exact;
      (side == 0 ? seen.left_px : seen.right_px) =
          detection ? std::optional(detection->points_px) : std::nullopt;
      (side == 0 ? exact.left_px : exact.right_px) =
          ProjectBoardFeatures(renderer.model(), corner_poses[i], r.board);
      r.observations.views.push_back(seen);
      r.truth.views.push_back(exact);
    }
  }
  return r;
}

// The recovered rig against the truth, as requirements C2–C4 of docs/calibration.md check it
// (focal length, principal point, baseline), within the tolerances given.
void ExpectRecovered(const StereoCalibrationResult& got, const SyntheticRig& rig, double focal_rel,
                     double centre_px, double baseline_m) {
  for (const auto& [result, truth] :
       {std::pair{&got.left_camera, &rig.left}, std::pair{&got.right_camera, &rig.right}}) {
    const auto k = truth->ToIntrinsics();
    ASSERT_TRUE(k);
    EXPECT_NEAR(result->intrinsics.fx_px, k->first.fx_px, focal_rel * k->first.fx_px);
    EXPECT_NEAR(result->intrinsics.fy_px, k->first.fy_px, focal_rel * k->first.fy_px);
    EXPECT_NEAR(result->intrinsics.cx_px, k->first.cx_px, centre_px);
    EXPECT_NEAR(result->intrinsics.cy_px, k->first.cy_px, centre_px);
  }
  EXPECT_NEAR(got.baseline_m, (rig.right.C() - rig.left.C()).norm(), baseline_m);
}

class SyntheticCalibration : public ::testing::Test {
 protected:
  // A calibration set as a careful user would take it: 36 stereo views of a 14×10 board of 15 mm
  // dots at 30 mm tilted 20–50° (Fig. 2.2), plus 4 views per camera deep in its image corners.
  static void SetUpTestSuite() {
    s_clean = new Rendered(RenderAndDetect("dots:14x10:0.03:0.015", 36, 2.0, 0.6, 1));
  }
  static void TearDownTestSuite() {
    delete s_clean;
    s_clean = nullptr;
  }
  static Rendered* s_clean;
};
Rendered* SyntheticCalibration::s_clean = nullptr;

TEST_F(SyntheticCalibration, DetectsEveryBoardAccurately) {
  const Rendered& r = *s_clean;
  double sum_sq = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.observations.views.size(); ++i) {
    const auto& seen = r.observations.views[i];
    const auto& exact = r.truth.views[i];
    ASSERT_EQ(seen.left_px.has_value(), exact.left_px.has_value()) << "view " << i;
    ASSERT_EQ(seen.right_px.has_value(), exact.right_px.has_value()) << "view " << i;
    for (const auto& [a, b] :
         {std::pair{&seen.left_px, &exact.left_px}, std::pair{&seen.right_px, &exact.right_px}}) {
      if (!a->has_value()) continue;
      for (std::size_t j = 0; j < (*a)->size(); ++j) {
        sum_sq += ((**a)[j] - (**b)[j]).squaredNorm();
        ++n;
      }
    }
  }
  // Dot centroids include the perspective bias (up to ~0.05 px here), which the
  // calibration removes; the rest is detector noise.
  EXPECT_LT(std::sqrt(sum_sq / n), 0.08);
}

TEST_F(SyntheticCalibration, RecoversTheRigFromRenderedImages) {
  auto got = CalibrateStereo(s_clean->observations);
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_LT(got->rms_px, 0.08);
  ExpectRecovered(*got, s_clean->rig, 0.0005, 0.3, 0.0005);
}

TEST_F(SyntheticCalibration, MeetsRequirementsC1ToC4WithPointTwoPixelCentroidNoise) {
  // Requirement C1's noise: 0.2 px centroid noise, read as a 2D error of RMS length 0.2 px
  // (σ = 0.2/√2 per axis), added to the detected centroids. Targets: RMS ≤ 0.25 px, focal
  // lengths within 0.1 %, principal points within 0.5 px, baseline within 1 mm.
  // Several noise draws, so that the figures are not one lucky sample.
  for (std::uint32_t seed : {9u, 10u, 11u}) {
    SCOPED_TRACE("noise seed " + std::to_string(seed));
    StereoObservations noisy = s_clean->observations;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.2 / std::sqrt(2.0));
    for (auto& v : noisy.views) {
      for (auto* pts : {&v.left_px, &v.right_px}) {
        if (!pts->has_value()) continue;
        for (auto& q : **pts) {
          // y first, in statements of their own: a call's arguments are evaluated in the
          // compiler's order (x86-64 builds of one call drew y first; aarch64 draws x first).
          const double dy = noise(rng), dx = noise(rng);
          q += Eigen::Vector2d(dx, dy);
        }
      }
    }
    auto got = CalibrateStereo(noisy);
    ASSERT_TRUE(got) << got.error().message;
    EXPECT_LE(got->rms_px, 0.25);
    ExpectRecovered(*got, s_clean->rig, 0.001, 0.5, 0.001);
  }
}

TEST_F(SyntheticCalibration, BiasCorrectionMatters) {
  // Without removing the dot-centroid perspective bias the fit is measurably worse.
  CalibrationOptions no_correction;
  no_correction.bias_correction_rounds = 0;
  auto plain = CalibrateStereo(s_clean->observations, no_correction);
  auto corrected = CalibrateStereo(s_clean->observations);
  ASSERT_TRUE(plain && corrected);
  EXPECT_LT(corrected->rms_px, plain->rms_px);
}

TEST(SyntheticCalibrationNoisy, MeetsTheFiguresWithNoisyBlurryImages) {
  // Image noise σ = 10 grey levels and blur σ = 0.8 px: detector noise ~0.08 px.
  const Rendered r = RenderAndDetect("dots:14x10:0.03:0.015", 36, 10.0, 0.8, 2);
  auto got = CalibrateStereo(r.observations);
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_LE(got->rms_px, 0.25);
  ExpectRecovered(*got, r.rig, 0.001, 0.5, 0.001);
}

}  // namespace
}  // namespace palace::calib
