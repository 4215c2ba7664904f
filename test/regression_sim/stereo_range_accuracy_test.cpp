// Regression (the stereo range requirements of docs/stereo.md, "Range on rendered scenes"):
// stereo range on rendered scenes against the renderer's exact truth — mean range error ≤ 0.5 %
// of range from 10 to 30 m (thesis §4.1.2: 1.3 %) — and the smallest box seen at 12 m (thesis:
// 15 cm at pyramid level 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace palace {
namespace {

struct RangeError {
  double mean_relative = 0;
  double density = 0;
  int checked = 0;
  // Disparity error against the truth over the checked pixels (d·(1 − r / r_true): the
  // disparity a pixel needed, from its range error) as a robust standard deviation (1.4826 ·
  // median |error|: the noise, not the few gross errors at edges), and the frame's own expected
  // disparity error (stereo::RefineStats).
  double disparity_sigma_px = 0;
  double expected_disparity_px = 0;
};

// Renders the scene at a pose and compares stereo range with the exact ray cast along each
// rectified-left pixel's ray.
RangeError MeasureRangeError(const sim::World& world, const sim::VehiclePose& pose,
                             double camera_pitch_rad, const stereo::StereoOptions& so) {
  sim::StereoRig rig = sim::DefaultStereoRig();
  rig.camera_pitch_rad = camera_pitch_rad;
  sim::StereoRenderer::Options options;
  options.sensor.noise_sigma_dn = 1.0;
  auto renderer = sim::StereoRenderer::Create(world, rig, options);
  EXPECT_TRUE(renderer) << renderer.error().message;
  if (!renderer) return {};
  auto frame = (*renderer)->Render(pose, 0);
  EXPECT_TRUE(frame);
  auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, so);
  EXPECT_TRUE(pipeline) << pipeline.error().message;
  stereo::StereoResult result;
  EXPECT_TRUE(pipeline->Compute(frame->left.grey_u8, frame->right.grey_u8, &result));
  const RigidTransform T = sim::TInertialFromBody(pose) * sim::TBodyFromRig(rig);
  const camera::CahvorModel rect_ned =
      sim::TransformModel(camera::CahvorModel(pipeline->rectified().left), T);
  const sim::WorldRayCaster caster(world);
  RangeError e;
  e.density = result.density;
  e.expected_disparity_px = result.refine.disparity_sigma_px;
  double sum = 0;
  std::vector<double> disparity_errors;
  for (int y = 0; y < result.range.range_m.rows; y += 5) {
    for (int x = 0; x < result.range.range_m.cols; x += 5) {
      const float r = result.range.range_m.at<float>(y, x);
      if (std::isnan(r)) continue;
      camera::Ray ray;
      if (!rect_ned.Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const auto truth = caster.Cast(ray.origin, ray.direction);
      if (!truth) continue;
      sum += std::abs(static_cast<double>(r) - *truth) / *truth;
      const double d = result.disparity.at<float>(y, x);
      disparity_errors.push_back(std::abs(d * (1.0 - static_cast<double>(r) / *truth)));
      ++e.checked;
    }
  }
  e.mean_relative = e.checked ? sum / e.checked : 1.0;
  if (!disparity_errors.empty()) {
    const auto mid = disparity_errors.begin() + disparity_errors.size() / 2;
    std::nth_element(disparity_errors.begin(), mid, disparity_errors.end());
    e.disparity_sigma_px = 1.4826 * *mid;
  }
  return e;
}

stereo::StereoOptions BlockMode() {
  stereo::StereoOptions o;
  o.match.mode = stereo::MatchMode::kBlock;
  o.match.cost = stereo::MatchCost::kSad;
  o.match.window_px = 9;
  o.match.texture_threshold = 4;
  return o;
}

TEST(StereoRangeAccuracy, MeanErrorFrom10To30m) {
  auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/thesis_fig4_11.yaml");
  ASSERT_TRUE(world) << world.error().message;
  for (double height : {10.0, 20.0, 30.0}) {
    sim::VehiclePose pose;
    pose.p_inertial_m = Eigen::Vector3d(0.3, -0.8, -height);
    pose.attitude = {DegToRad(1.0), DegToRad(-2.0), DegToRad(15.0)};
    const RangeError sgm = MeasureRangeError(*world, pose, DegToRad(-90), stereo::StereoOptions{});
    const RangeError block = MeasureRangeError(*world, pose, DegToRad(-90), BlockMode());
    std::printf(
        "height %4.1f m: mean |range error| %.3f %% (semi-global, density %.1f %%), "
        "%.3f %% (block, density %.1f %%)\n",
        height, 100 * sgm.mean_relative, 100 * sgm.density, 100 * block.mean_relative,
        100 * block.density);
    EXPECT_GT(sgm.checked, 5000) << height;
    EXPECT_GT(block.checked, 5000) << height;
    // The requirement of 0.5 % range error at every height, for both modes: measured
    // 0.15 / 0.25 / 0.31 % (sgm) and 0.16 / 0.25 / 0.36 % (block) with the default sub-pixel
    // refinement on the images; without it the semi-global sum's pull towards whole pixels left
    // 0.60 % at 30 m (disparity ≈ 17 px there).
    EXPECT_LT(block.mean_relative, 0.005) << height;
    EXPECT_LT(sgm.mean_relative, 0.005) << height;
  }
}

// In a dim lot (the campaign's 25 % light) the image noise, not the fit's pull, dominates the
// cost fit's error: the refinement must still replace most fits there (its 0.1 px limit; at
// the former 0.05 px it left nearly all of them), cameras 30° from vertical so the fractions
// sweep the whole pixel.
TEST(StereoRangeAccuracy, DimLightRefinementBeatsTheFit) {
  auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/thesis_fig4_11.yaml");
  ASSERT_TRUE(world) << world.error().message;
  world->lighting.level = 0.4375;  // 0.25 + 0.75 · 25 %, as palace_campaign's lighting slider
  sim::VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(-6.0, 0.4, -12.0);
  pose.attitude = {DegToRad(1.0), DegToRad(-1.0), DegToRad(5.0)};
  stereo::StereoOptions fit_only, former;
  fit_only.refine.window_px = 0;
  former.refine.max_sigma_px = 0.05;
  const RangeError refined =
      MeasureRangeError(*world, pose, DegToRad(-60), stereo::StereoOptions{});
  const RangeError fit = MeasureRangeError(*world, pose, DegToRad(-60), fit_only);
  const RangeError strict = MeasureRangeError(*world, pose, DegToRad(-60), former);
  std::printf(
      "25 %% light, 12 m: mean |range error| %.3f %% refined, %.3f %% at the former "
      "0.05 px limit, %.3f %% the cost fit alone\n",
      100 * refined.mean_relative, 100 * strict.mean_relative, 100 * fit.mean_relative);
  EXPECT_GT(refined.checked, 5000);
  EXPECT_LT(refined.mean_relative, 0.95 * fit.mean_relative);     // measured 0.42 against 0.47 %
  EXPECT_LT(refined.mean_relative, 0.95 * strict.mean_relative);  // 0.47 %
}

// The frame's expected disparity error (what SLAD's noise model takes from a dim frame) follows
// the error the stereo makes, from a lit lot to the campaign's darkest, from the images alone:
// kDisparitySigmaFactor was measured on rendered flat ground (docs/stereo.md); here a lot with
// other texture, painted lines and boxes, 12 m up, 30° from vertical.
TEST(StereoRangeAccuracy, TheFramesExpectedDisparityErrorFollowsTheMeasuredOne) {
  auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/thesis_fig4_11.yaml");
  ASSERT_TRUE(world) << world.error().message;
  sim::VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(-6.0, 0.4, -12.0);
  pose.attitude = {DegToRad(1.0), DegToRad(-1.0), DegToRad(5.0)};
  double previous = 0;
  for (const double light : {0.85, 0.4375, 0.25}) {  // the campaign's 80, 25 and 0 %
    world->lighting.level = light;
    const RangeError e = MeasureRangeError(*world, pose, DegToRad(-60), stereo::StereoOptions{});
    std::printf("light %.3f: disparity error %.3f px (robust sigma), expected %.3f px\n", light,
                e.disparity_sigma_px, e.expected_disparity_px);
    ASSERT_GT(e.checked, 5000);
    // Measured 0.088 / 0.090, 0.173 / 0.177 and 0.341 / 0.337 px.
    EXPECT_GT(e.expected_disparity_px, 0.8 * e.disparity_sigma_px) << light;
    EXPECT_LT(e.expected_disparity_px, 1.25 * e.disparity_sigma_px) << light;
    EXPECT_GT(e.expected_disparity_px, previous) << light;  // dimmer, noisier
    previous = e.expected_disparity_px;
  }
}

// A 10 cm box 12 m from the camera (the §4.1.2 set-up of Fig. 4.4: 10 m up, cameras 30° from
// vertical) at pyramid level 1: its top must stand out of the ground in the range map.
TEST(StereoRangeAccuracy, TenCentimetreBoxAt12mIsDistinctAtPyramidLevel1) {
  sim::World world;
  sim::BoxSpec box;
  box.center_ne_m = Eigen::Vector2d(6.6, 0.0);  // 10 m down, 6.6 m ahead: 12.0 m away
  box.size_m = Eigen::Vector3d(1.2, 1.2, 0.10);
  box.albedo = 0.45;
  world.boxes.push_back(box);
  sim::StereoRig rig = sim::DefaultStereoRig();
  sim::StereoRenderer::Options options;
  options.sensor.noise_sigma_dn = 1.0;
  auto renderer = sim::StereoRenderer::Create(world, rig, options);
  ASSERT_TRUE(renderer) << renderer.error().message;
  sim::VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(0, 0, -10);
  auto frame = (*renderer)->Render(pose, 0);
  ASSERT_TRUE(frame);
  for (const bool semi_global : {true, false}) {
    stereo::StereoOptions so = semi_global ? stereo::StereoOptions{} : BlockMode();
    so.pyramid_level = 1;
    auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, so);
    ASSERT_TRUE(pipeline);
    stereo::StereoResult result;
    ASSERT_TRUE(pipeline->Compute(frame->left.grey_u8, frame->right.grey_u8, &result));
    const RigidTransform T = sim::TInertialFromBody(pose) * sim::TBodyFromRig(rig);
    double top_sum = 0, top_n = 0, ground_sum = 0, ground_sq = 0, ground_n = 0;
    for (int y = 0; y < result.range.point_m.rows; ++y) {
      for (int x = 0; x < result.range.point_m.cols; ++x) {
        const cv::Vec3f p = result.range.point_m.at<cv::Vec3f>(y, x);
        if (std::isnan(p[0])) continue;
        const Eigen::Vector3d q = T * Eigen::Vector3d(p[0], p[1], p[2]);
        const Eigen::Vector2d off = (q.head<2>() - box.center_ne_m).cwiseAbs();
        const double h = -q.z();
        if (off.maxCoeff() < 0.4) {
          top_sum += h;
          ++top_n;
        } else if (off.maxCoeff() > 1.2 && off.maxCoeff() < 3.0) {
          ground_sum += h;
          ground_sq += h * h;
          ++ground_n;
        }
      }
    }
    ASSERT_GT(top_n, 10);
    ASSERT_GT(ground_n, 100);
    const double top = top_sum / top_n, ground = ground_sum / ground_n;
    const double ground_sigma = std::sqrt(std::max(0.0, ground_sq / ground_n - ground * ground));
    std::printf("%s, level 1: box top %.3f m over %d px, ground %.3f m (sigma %.3f) over %d px\n",
                semi_global ? "semi-global" : "block", top, static_cast<int>(top_n), ground,
                ground_sigma, static_cast<int>(ground_n));
    // Distinct: a step of the right size (measured 0.12 m in both modes; the ground's scatter
    // 2.2 cm per pixel with the sub-pixel refinement, 3.0–4.2 cm without), and the top's mean
    // more than five standard errors of the ground's scatter above it.
    EXPECT_GT(top - ground, 0.05);
    EXPECT_LT(top - ground, 0.17);
    EXPECT_GT(top - ground, 5.0 * ground_sigma / std::sqrt(top_n));
  }
}

}  // namespace
}  // namespace palace
