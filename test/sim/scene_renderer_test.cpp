// Regression: the rasterised range and pixel positions against the analytic projection.
#include "palace/sim/scene_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "palace/core/frames.hpp"
#include "support/box_scene.hpp"

namespace palace::sim {
namespace {

// A camera 12 m above the ground looking straight down, image up = north:
// camera x = east, y = south, z = down (a right-handed frame).
camera::CahvModel DownwardCamera(double height_m) {
  Eigen::Matrix3d R_world_from_camera;
  R_world_from_camera.col(0) = Eigen::Vector3d(0, 1, 0);
  R_world_from_camera.col(1) = Eigen::Vector3d(-1, 0, 0);
  R_world_from_camera.col(2) = Eigen::Vector3d(0, 0, 1);
  return camera::CahvModel::FromPinhole(520.0, 518.0, 321.3, 238.6, R_world_from_camera,
                                        Eigen::Vector3d(0.3, -0.2, -height_m), {640, 480});
}

class SceneRendererTest : public ::testing::TestWithParam<GlBackend> {
 protected:
  void SetUp() override {
    auto context = GlContext::Create(GetParam());
    ASSERT_TRUE(context) << context.error().message;
    m_context = std::move(*context);
  }
  std::unique_ptr<GlContext> m_context;
};

TEST_P(SceneRendererTest, BoxAtTwelveMetresMatchesTheAnalyticProjection) {
  // One 1.2 × 0.8 × 0.5 m box, turned 30°, seen from 12 m.
  const World world = test::OneBoxWorld();
  const BoxSpec& box = world.boxes.front();
  auto renderer = SceneRenderer::Create(m_context.get(), world, 640, 480);
  ASSERT_TRUE(renderer) << renderer.error().message;
  const camera::CahvModel cam = DownwardCamera(12.0);
  auto view = (*renderer)->Render(cam);
  ASSERT_TRUE(view) << view.error().message;

  double worst_top_range_m = 0, worst_ground_range_m = 0;
  int top_pixels = 0, misclassified = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      camera::Ray ray;
      ASSERT_TRUE(cam.Unproject(Eigen::Vector2d(x, y), &ray));
      const double rendered = static_cast<double>(view->range_m.at<float>(y, x));
      const test::BoxRayTruth truth = test::AnalyseBoxRay(box, ray, 519.0);
      const bool on_top = std::abs(rendered - truth.top_range_m) < 0.01;
      if (truth.margin_px > 0.05) {
        ++top_pixels;
        worst_top_range_m = std::max(worst_top_range_m, std::abs(rendered - truth.top_range_m));
        misclassified += on_top ? 0 : 1;
      } else if (truth.margin_px < -0.05) {
        misclassified += on_top ? 1 : 0;
      }
      if (truth.ground_clear) {
        worst_ground_range_m =
            std::max(worst_ground_range_m, std::abs(rendered - truth.ground_range_m));
      }
    }
  }
  EXPECT_GT(top_pixels, 1500);  // 1.2 × 0.8 m at 11.5 m: about 54 × 36 px
  std::printf("box top: %d px; worst range error top %.2e m, ground %.2e m\n", top_pixels,
              worst_top_range_m, worst_ground_range_m);
  // Pixel positions: every pixel whose centre is more than 0.05 px inside or outside the
  // analytic outline is classified as the analytic projection says.
  EXPECT_EQ(misclassified, 0);
  // Range: within 1 mm.
  EXPECT_LT(worst_top_range_m, 1e-3);
  EXPECT_LT(worst_ground_range_m, 1e-3);
}

TEST_P(SceneRendererTest, RendersTheBundledParkingLotWithTexture) {
  auto world = ReadWorld(std::string(PALACE_SOURCE_DIR) + "/data/worlds/parking_lot.yaml");
  ASSERT_TRUE(world) << world.error().message;
  auto renderer = SceneRenderer::Create(m_context.get(), *world, 640, 480);
  ASSERT_TRUE(renderer) << renderer.error().message;
  EXPECT_GT((*renderer)->triangle_count(), 2000);
  auto view = (*renderer)->Render(DownwardCamera(20.0));
  ASSERT_TRUE(view) << view.error().message;
  cv::Scalar mean, stddev;
  cv::meanStdDev(view->grey_u8, mean, stddev);
  EXPECT_GT(stddev[0], 8.0);  // textured, not a flat grey
  EXPECT_GT(mean[0], 30.0);
  double min_range = 0, max_range = 0;
  cv::minMaxLoc(view->range_m, &min_range, &max_range);
  EXPECT_GT(min_range, 20.0 - 1.6);  // the tallest cars are 1.45 m
  EXPECT_LT(max_range, 40.0);        // the whole view is ground, nothing is sky
}

// A photograph on the ground (here the shared aerial frame): the grey image is the
// photograph's, tiled and mirrored, at the procedural texture's mean; the range (the truth) is
// the same to the bit.
TEST_P(SceneRendererTest, SharedDataAPhotographOnTheGroundChangesTheImageNotTheRange) {
  auto photo = ReadWorld(std::string(PALACE_SOURCE_DIR) + "/data/worlds/open_ground_aero3.yaml");
  ASSERT_TRUE(photo) << photo.error().message;
  World procedural = *photo;
  procedural.ground.texture_image.clear();
  cv::Mat grey[2], range[2];
  for (int k = 0; k < 2; ++k) {
    auto renderer = SceneRenderer::Create(m_context.get(), k == 0 ? procedural : *photo, 640, 480);
    ASSERT_TRUE(renderer) << renderer.error().message;
    auto view = (*renderer)->Render(DownwardCamera(20.0));
    ASSERT_TRUE(view) << view.error().message;
    grey[k] = view->grey_u8.clone();
    range[k] = view->range_m.clone();
  }
  EXPECT_EQ(cv::norm(range[0], range[1], cv::NORM_INF), 0.0);
  cv::Mat diff;
  cv::absdiff(grey[0], grey[1], diff);
  EXPECT_GT(cv::mean(diff)[0], 5.0);  // a different texture
  // The photograph has texture, and the procedural ground's brightness (means within a fifth).
  cv::Scalar mean[2], sd[2];
  for (int k = 0; k < 2; ++k)
    cv::meanStdDev(grey[k], mean[k], sd[k]);
  EXPECT_GT(sd[1][0], 8.0);
  EXPECT_NEAR(mean[1][0] / mean[0][0], 1.0, 0.2);
  // A world whose photograph cannot be decoded is refused by name.
  World bad = *photo;
  bad.ground.texture_image = std::string(PALACE_SOURCE_DIR) + "/data/worlds/parking_lot.yaml";
  auto refused = SceneRenderer::Create(m_context.get(), bad, 64, 48);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("ground.texture_image"), std::string::npos)
      << refused.error().message;
}

TEST_P(SceneRendererTest, RefusesAMismatchedCamera) {
  auto renderer = SceneRenderer::Create(m_context.get(), World{}, 320, 240);
  ASSERT_TRUE(renderer);
  auto view = (*renderer)->Render(DownwardCamera(10.0));
  ASSERT_FALSE(view);
  EXPECT_NE(view.error().message.find("640x480"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Backends, SceneRendererTest,
                         ::testing::Values(GlBackend::kEgl, GlBackend::kOsmesa),
                         [](const auto& test_info) {
                           return std::string(ToString(test_info.param));
                         });

}  // namespace
}  // namespace palace::sim
