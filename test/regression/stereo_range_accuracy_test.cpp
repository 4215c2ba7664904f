// Regression (issue 4): stereo range on rendered scenes against the renderer's exact truth —
// mean range error ≤ 0.5 % of range from 10 to 30 m (thesis §4.1.2: 1.3 %).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace palace {
namespace {

struct RangeError {
  double mean_relative = 0;
  double density = 0;
  int checked = 0;
};

// Renders the scene at a pose and compares stereo range with the exact ray cast along each
// rectified-left pixel's ray.
RangeError MeasureRangeError(const sim::World& world, const sim::VehiclePose& pose,
                             double camera_pitch_rad, int pyramid_level) {
  sim::StereoRig rig = sim::DefaultStereoRig();
  rig.camera_pitch_rad = camera_pitch_rad;
  sim::StereoRenderer::Options options;
  options.sensor.noise_sigma_dn = 1.0;
  auto renderer = sim::StereoRenderer::Create(world, rig, options);
  EXPECT_TRUE(renderer) << renderer.error().message;
  if (!renderer) return {};
  auto frame = (*renderer)->Render(pose, 0);
  EXPECT_TRUE(frame);
  stereo::StereoOptions so;
  so.pyramid_level = pyramid_level;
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
  double sum = 0;
  for (int y = 0; y < result.range.range_m.rows; y += 5) {
    for (int x = 0; x < result.range.range_m.cols; x += 5) {
      const float r = result.range.range_m.at<float>(y, x);
      if (std::isnan(r)) continue;
      camera::Ray ray;
      if (!rect_ned.Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const auto truth = caster.Cast(ray.origin, ray.direction);
      if (!truth) continue;
      sum += std::abs(static_cast<double>(r) - *truth) / *truth;
      ++e.checked;
    }
  }
  e.mean_relative = e.checked ? sum / e.checked : 1.0;
  return e;
}

TEST(StereoRangeAccuracy, MeanErrorUnderHalfAPercentFrom10To30m) {
  auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/thesis_fig4_11.yaml");
  ASSERT_TRUE(world) << world.error().message;
  for (double height : {10.0, 20.0, 30.0}) {
    sim::VehiclePose pose;
    pose.p_inertial_m = Eigen::Vector3d(0.3, -0.8, -height);
    pose.attitude = {DegToRad(1.0), DegToRad(-2.0), DegToRad(15.0)};
    const RangeError e = MeasureRangeError(*world, pose, DegToRad(-90), 0);
    std::printf(
        "height %4.1f m: mean |range error| %.3f %% of range over %d pixels, density %.1f %%\n",
        height, 100 * e.mean_relative, e.checked, 100 * e.density);
    EXPECT_GT(e.checked, 5000) << height;
    EXPECT_LT(e.mean_relative, 0.005) << height;
  }
}

}  // namespace
}  // namespace palace
