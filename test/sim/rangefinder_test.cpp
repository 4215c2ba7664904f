#include "palace/sim/rangefinder.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "palace/core/frames.hpp"
#include "palace/sim/scene_renderer.hpp"
#include "support/box_scene.hpp"

namespace palace::sim {
namespace {

TEST(WorldRayCaster, HitsTheBoxTopAndTheGroundExactly) {
  const WorldRayCaster caster(test::OneBoxWorld());
  // Straight down onto the box top from 12 m: 11.5 m.
  auto top = caster.Cast({1.0, 2.0, -12.0}, {0, 0, 1});
  ASSERT_TRUE(top);
  EXPECT_NEAR(*top, 11.5, 1e-6);
  // A 30° slant onto open ground from 10 m: 10 / cos 30°.
  const Eigen::Vector3d slant(std::sin(DegToRad(30)), 0, std::cos(DegToRad(30)));
  auto ground = caster.Cast({-20.0, -20.0, -10.0}, slant);
  ASSERT_TRUE(ground);
  EXPECT_NEAR(*ground, 10.0 / std::cos(DegToRad(30)), 1e-6);
  // Upwards: nothing.
  EXPECT_FALSE(caster.Cast({0, 0, -5}, {0, 0, -1}));
}

TEST(SimulatedRangefinder, ErrorsFollowTheLd90Model) {
  const RangefinderErrorModel model;
  SimulatedRangefinder laser(model, 7);
  EXPECT_LE(std::abs(laser.bias_m()), model.accuracy_m);
  double sum = 0, sum_sq = 0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    auto r = laser.Measure(12.0);
    ASSERT_TRUE(r);
    sum += *r - 12.0;
    sum_sq += (*r - 12.0) * (*r - 12.0);
  }
  const double mean = sum / kN;
  const double sigma = std::sqrt(sum_sq / kN - mean * mean);
  EXPECT_NEAR(mean, laser.bias_m(), 0.002);
  EXPECT_NEAR(sigma, model.noise_sigma_m, 0.002);
  EXPECT_FALSE(laser.Measure(200.0));  // beyond 150 m
  EXPECT_FALSE(laser.Measure(std::nullopt));
}

TEST(WorldRayCaster, AgreesWithTheRenderedRangeOnTheOpticalAxis) {
  // The laser sits on the left camera's optical axis; at the principal point (an integer
  // pixel here) the rendered range and the ray cast must agree.
  auto world = ReadWorld(std::string(PALACE_SOURCE_DIR) + "/data/worlds/parking_lot.yaml");
  ASSERT_TRUE(world);
  auto context = GlContext::Create();
  ASSERT_TRUE(context) << context.error().message;
  auto renderer = SceneRenderer::Create(context->get(), *world, 640, 480);
  ASSERT_TRUE(renderer);
  const WorldRayCaster caster(*world);
  for (const Eigen::Vector3d& C : {Eigen::Vector3d(-25, -3, -15), Eigen::Vector3d(-30, 8, -22)}) {
    const auto cam = camera::CahvModel::FromPinhole(520, 520, 320, 240,
                                                    RBodyFromCamera(DegToRad(-35)), C, {640, 480});
    auto view = (*renderer)->Render(cam);
    ASSERT_TRUE(view);
    auto cast = caster.Cast(cam.C(), cam.A());
    ASSERT_TRUE(cast);
    EXPECT_NEAR(static_cast<double>(view->range_m.at<float>(240, 320)), *cast, 1e-3);
  }
}

}  // namespace
}  // namespace palace::sim
