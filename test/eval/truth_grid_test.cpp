#include "palace/eval/truth_grid.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <limits>

#include "palace/sim/landing_truth.hpp"

namespace palace::eval {
namespace {

// A point image holding the given north-east points on the ground, and one of sky (NaN).
cv::Mat PointsAt(std::initializer_list<Eigen::Vector2d> ne_m) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat points(1, static_cast<int>(ne_m.size()) + 1, CV_32FC3, cv::Scalar(nan, nan, nan));
  int x = 0;
  for (const Eigen::Vector2d& p : ne_m)
    points.at<cv::Vec3f>(0, x++) =
        cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), 0);
  return points;
}

sim::World WorldOfGround(double north_m, double east_m) {
  sim::World world;
  world.ground.size_m = Eigen::Vector2d(north_m, east_m);
  return world;
}

TEST(TruthGridFor, AViewInsideTheGroundGetsTheGridCoveringItsPoints) {
  const cv::Mat points = PointsAt({{-2.0, 1.0}, {4.0, 3.0}});
  auto grid = TruthGridFor(sim::World{}, points, 0.05, 3.0, 200.0);
  ASSERT_TRUE(grid) << grid.error().message;
  EXPECT_DOUBLE_EQ(grid->center_ne_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(grid->center_ne_m.y(), 2.0);
  EXPECT_NEAR(grid->size_m, 6.0 + 2 * 3.0, 1e-9);  // the widest span plus two margins
  EXPECT_DOUBLE_EQ(grid->cell_m, 0.05);
}

TEST(TruthGridFor, AViewPastTheGroundsCornerIsMovedOntoTheGround) {
  // Points n 5..9, e −9..−6 on a 20 × 20 m ground: the covering grid (10 m of 0.5 m cells,
  // exact in binary, centred at
  // (7, −7.5)) reaches past the edge; on the ground its centre can be at most 5 m out.
  const sim::World world = WorldOfGround(20.0, 20.0);
  const cv::Mat points = PointsAt({{5.0, -9.0}, {9.0, -6.0}});
  auto covering = sim::GridCoveringPoints(points, 0.5, 3.0, 200.0);
  ASSERT_TRUE(covering);
  EXPECT_FALSE(sim::ComputeLandingTruth(world, sim::LanderSpec{}, *covering));

  auto grid = TruthGridFor(world, points, 0.5, 3.0, 200.0);
  ASSERT_TRUE(grid) << grid.error().message;
  EXPECT_DOUBLE_EQ(grid->size_m, 10.0);
  EXPECT_DOUBLE_EQ(grid->center_ne_m.x(), 5.0);
  EXPECT_DOUBLE_EQ(grid->center_ne_m.y(), -5.0);
  auto truth = sim::ComputeLandingTruth(world, sim::LanderSpec{}, *grid);
  EXPECT_TRUE(truth) << truth.error().message;
}

TEST(TruthGridFor, AGridWiderThanTheGroundShrinksToItsNarrowerSide) {
  // A 16 m span on an 8 × 30 m ground: 8 m wide, centred north-south, east as covered.
  const sim::World world = WorldOfGround(8.0, 30.0);
  const cv::Mat points = PointsAt({{-5.0, 1.0}, {5.0, 3.0}});
  auto grid = TruthGridFor(world, points, 0.5, 3.0, 200.0);
  ASSERT_TRUE(grid) << grid.error().message;
  EXPECT_DOUBLE_EQ(grid->size_m, 8.0);
  EXPECT_DOUBLE_EQ(grid->center_ne_m.x(), 0.0);
  EXPECT_DOUBLE_EQ(grid->center_ne_m.y(), 2.0);
  EXPECT_TRUE(sim::ComputeLandingTruth(world, sim::LanderSpec{}, *grid));
}

TEST(TruthGridFor, TheLargestSizeIsTheCallers) {
  // (palace_render allows 400 m, the SLAD campaign 200 m.)
  const cv::Mat points = PointsAt({{-100.0, 0.0}, {100.0, 0.0}});
  auto wide = TruthGridFor(sim::World{}, points, 0.5, 3.0, 400.0);
  auto narrow = TruthGridFor(sim::World{}, points, 0.5, 3.0, 50.0);
  ASSERT_TRUE(wide);
  ASSERT_TRUE(narrow);
  EXPECT_NEAR(wide->size_m, 206.0, 1e-9);
  EXPECT_DOUBLE_EQ(narrow->size_m, 50.0);
}

TEST(TruthGridFor, AViewOfSkyOnlyHasNoGrid) {
  auto grid = TruthGridFor(sim::World{}, PointsAt({}), 0.05, 3.0, 200.0);
  ASSERT_FALSE(grid);
  EXPECT_EQ(grid.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace palace::eval
