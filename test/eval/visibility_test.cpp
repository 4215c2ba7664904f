#include "palace/eval/visibility.hpp"

#include <gtest/gtest.h>

#include "eval_scene.hpp"

namespace palace::eval {
namespace {

TEST(InsideImage, TheBorderIsCountedFromThePixelCentresAtTheEdges) {
  const camera::ImageSize size{320, 240};
  EXPECT_TRUE(InsideImage({8.5, 8.5}, size, 8.5));
  EXPECT_TRUE(InsideImage({310.5, 230.5}, size, 8.5));  // 319 − 8.5, 239 − 8.5
  EXPECT_FALSE(InsideImage({8.4, 100.0}, size, 8.5));
  EXPECT_FALSE(InsideImage({100.0, 8.4}, size, 8.5));
  EXPECT_FALSE(InsideImage({310.6, 100.0}, size, 8.5));
  EXPECT_FALSE(InsideImage({100.0, 230.6}, size, 8.5));
  EXPECT_TRUE(InsideImage({0.0, 239.0}, size, 0.0));
}

TEST(SeesPoint, APointBehindTheBoxIsHiddenAndItsTopIsSeen) {
  const sim::World world = test::BoxWorld();
  const sim::WorldRayCaster caster(world);
  const sim::PosedRig rig = test::NadirRig();
  const camera::CahvorModel& left = rig.left;
  // The ground point on the line from the camera through the centre of the box's top.
  const Eigen::Vector3d top_ned_m(0.0, 0.0, -0.5);
  const Eigen::Vector3d d = top_ned_m - left.C();
  const Eigen::Vector3d behind_ned_m = left.C() + (-left.C().z() / d.z()) * d;
  ASSERT_NEAR(behind_ned_m.z(), 0.0, 1e-12);
  EXPECT_FALSE(SeesPoint(left, caster, behind_ned_m, 0.0));
  EXPECT_TRUE(SeesPoint(left, caster, top_ned_m, 0.0));
  // Without the box the same ground point is in plain view.
  EXPECT_TRUE(SeesPoint(left, sim::WorldRayCaster(sim::World{}), behind_ned_m, 0.0));
  // Open ground beside the box, and ground outside the view.
  EXPECT_TRUE(SeesPoint(left, caster, Eigen::Vector3d(3.0, 2.0, 0.0), 0.0));
  EXPECT_FALSE(SeesPoint(left, caster, Eigen::Vector3d(40.0, 0.0, 0.0), 0.0));
}

TEST(SeesPoint, ThePointsOwnSurfaceDoesNotHideIt) {
  // A point a little below the box's top (within kHiddenToleranceM, as a truth cell's height
  // rounds) is the top itself; one 10 cm below is inside the box, hidden by its top.
  const sim::WorldRayCaster caster(test::BoxWorld());
  const camera::CahvorModel& left = test::NadirRig().left;
  EXPECT_TRUE(SeesPoint(left, caster, Eigen::Vector3d(0.2, 0.1, -0.5 + 0.03), 0.0));
  EXPECT_FALSE(SeesPoint(left, caster, Eigen::Vector3d(0.2, 0.1, -0.5 + 0.10), 0.0));
}

TEST(SeesPoint, APointNearTheImageBorderIsOutsideAWiderBorder) {
  const sim::WorldRayCaster caster(sim::World{});
  const camera::CahvorModel& left = test::NadirRig().left;
  // The ground point seen at pixel (4, 120): inside the image, not 8.5 px inside it.
  camera::Ray ray;
  ASSERT_TRUE(left.Unproject(Eigen::Vector2d(4.0, 120.0), &ray));
  const Eigen::Vector3d p = ray.origin + (-ray.origin.z() / ray.direction.z()) * ray.direction;
  EXPECT_TRUE(SeesPoint(left, caster, p, 0.0));
  EXPECT_TRUE(SeesPoint(left, caster, p, 3.5));
  EXPECT_FALSE(SeesPoint(left, caster, p, 8.5));
}

TEST(StereoBorderPx, TwoPixelsAndHalfTheWidestWindowAtFullResolution) {
  EXPECT_DOUBLE_EQ(StereoBorderPx(9, 0), 6.5);  // the stereo's default windows
  EXPECT_DOUBLE_EQ(StereoBorderPx(13, 0), 8.5);
  EXPECT_DOUBLE_EQ(StereoBorderPx(9, 1), 13.0);
  EXPECT_DOUBLE_EQ(StereoBorderPx(9, 2), 26.0);
}

}  // namespace
}  // namespace palace::eval
