// Regression (the simulator's truth requirements, docs/simulator.md): a box at 12 m rendered
// through a distorted CAHVOR camera — every pixel more than 0.05 px from the analytic outline on
// the right side of it, range within 1e-4 m of the analytic CAHVOR ray (the requirement:
// ≤ 0.05 px and ≤ 1 mm). The same with the
// grey supersampled 2×2: the truth, cast with candidates from the 2× triangle ids, stays exact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "palace/core/frames.hpp"
#include "palace/sim/cahvor_renderer.hpp"
#include "palace/sim/object_ids.hpp"
#include "support/box_scene.hpp"

namespace palace::sim {
namespace {

// Barrel distortion with a slightly tilted axis, 12 m above the ground looking down.
camera::CahvorModel DistortedDownwardCamera() {
  RigidTransform T_world_from_camera;
  T_world_from_camera.R.col(0) = Eigen::Vector3d(0, 1, 0);
  T_world_from_camera.R.col(1) = Eigen::Vector3d(-1, 0, 0);
  T_world_from_camera.R.col(2) = Eigen::Vector3d(0, 0, 1);
  T_world_from_camera.t = Eigen::Vector3d(0.3, -0.2, -12.0);
  return camera::CahvorModel::FromIntrinsics(
      {520.0, 518.0, 321.3, 238.6, 0.003, -0.002, 0.0, -0.12, 0.03}, T_world_from_camera,
      {640, 480});
}

void CheckRangeFollowsTheDistortedRays(int supersample) {
  auto context = GlContext::Create();
  ASSERT_TRUE(context) << context.error().message;
  const World world = test::OneBoxWorld();
  const BoxSpec& box = world.boxes.front();
  const camera::CahvorModel cam = DistortedDownwardCamera();
  auto renderer = CahvorRenderer::Create(context->get(), world, cam, supersample);
  ASSERT_TRUE(renderer) << renderer.error().message;
  // Barrel distortion widens the field: the linear image must be larger than the output.
  EXPECT_GT((*renderer)->linear_size().width, 640);
  auto view = (*renderer)->Render(cam);
  ASSERT_TRUE(view) << view.error().message;

  const int box_id = FirstObjectId(world, ObjectKind::kBox);
  double worst_m = 0;
  int checked = 0, misclassified = 0, edge_pixels = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      camera::Ray ray;
      ASSERT_TRUE(cam.Unproject(Eigen::Vector2d(x, y), &ray));
      const double rendered = static_cast<double>(view->range_m.at<float>(y, x));
      const int object = view->object_id.at<int>(y, x);
      const test::BoxRayTruth truth = test::AnalyseBoxRay(box, ray, 519.0);
      const bool on_top = std::abs(rendered - truth.top_range_m) < 0.01;
      // Truth is cast along the exact CAHVOR ray: the edge is where the analytic outline is.
      if (std::abs(truth.margin_px) < 2.0) ++edge_pixels;
      if (truth.margin_px > 0.05) misclassified += on_top && object == box_id ? 0 : 1;
      if (truth.margin_px < -0.05) misclassified += on_top ? 1 : 0;  // a side may show
      double expected = -1;
      if (truth.margin_px > 0.05) expected = truth.top_range_m;
      if (truth.ground_clear) expected = truth.ground_range_m;
      if (truth.ground_clear) misclassified += object == kGroundObject ? 0 : 1;
      if (expected > 0) {
        worst_m = std::max(worst_m, std::abs(rendered - expected));
        ++checked;
      }
    }
  }
  std::printf(
      "post-warp (supersample %d): %d pixels checked (%d within 2 px of the outline), worst "
      "range error %.2e m, %d inexact\n",
      supersample, checked, edge_pixels, worst_m, (*renderer)->inexact_pixels());
  EXPECT_GT(checked, 280000);
  EXPECT_GT(edge_pixels, 500);
  EXPECT_EQ(misclassified, 0);
  EXPECT_LT(worst_m, 1e-4);
  EXPECT_EQ((*renderer)->inexact_pixels(), 0);
}

TEST(CahvorRenderer, RangeFollowsTheDistortedRays) {
  CheckRangeFollowsTheDistortedRays(1);
}

TEST(CahvorRenderer, RangeFollowsTheDistortedRaysSupersampled) {
  CheckRangeFollowsTheDistortedRays(2);
}

TEST(CahvorRenderer, RefusesABadSupersample) {
  auto context = GlContext::Create();
  ASSERT_TRUE(context);
  for (int s : {0, 4}) {
    auto renderer = CahvorRenderer::Create(context->get(), World{}, DistortedDownwardCamera(), s);
    ASSERT_FALSE(renderer);
    EXPECT_EQ(renderer.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(renderer.error().message.find("supersample must be 1 to 3"), std::string::npos)
        << renderer.error().message;
  }
}

TEST(CahvorRenderer, RefusesAnotherCamerasIntrinsics) {
  auto context = GlContext::Create();
  ASSERT_TRUE(context);
  const camera::CahvorModel cam = DistortedDownwardCamera();
  auto renderer = CahvorRenderer::Create(context->get(), World{}, cam);
  ASSERT_TRUE(renderer);
  auto k = cam.ToIntrinsics();
  ASSERT_TRUE(k);
  k->first.fx_px += 10;
  auto view =
      (*renderer)->Render(camera::CahvorModel::FromIntrinsics(k->first, k->second, cam.size()));
  ASSERT_FALSE(view);
  EXPECT_NE(view.error().message.find("intrinsics differ"), std::string::npos);
}

}  // namespace
}  // namespace palace::sim
