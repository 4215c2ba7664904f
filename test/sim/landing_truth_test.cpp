#include "palace/sim/landing_truth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace palace::sim {
namespace {

// Distance from a point to an axis-aligned (heading 0) box's footprint.
double DistanceToBox(const BoxSpec& box, const Eigen::Vector2d& ne) {
  const Eigen::Vector2d d = (ne - box.center_ne_m).cwiseAbs() - 0.5 * box.size_m.head<2>();
  return d.cwiseMax(0.0).norm();
}

World WorldWithBox(double height_m) {
  World world;
  BoxSpec box;
  box.center_ne_m = Eigen::Vector2d(1.0, -2.0);
  box.size_m = Eigen::Vector3d(1.0, 0.6, height_m);
  world.boxes.push_back(box);
  return world;
}

TruthGrid SmallGrid() {
  TruthGrid grid;
  grid.center_ne_m = Eigen::Vector2d(1.0, -2.0);
  grid.size_m = 14.0;
  grid.cell_m = 0.05;
  return grid;
}

TEST(LandingTruth, BareGroundIsSafeEverywhere) {
  auto truth = ComputeLandingTruth(World{}, LanderSpec{}, SmallGrid());
  ASSERT_TRUE(truth) << truth.error().message;
  EXPECT_EQ(truth->safe_cells(), 280 * 280);
  EXPECT_TRUE(std::isinf(truth->distance_to_hazard_m.at<float>(10, 10)));
}

TEST(LandingTruth, ATallBoxIsUnsafeWithinHalfABaseOfItsOutline) {
  const World world = WorldWithBox(0.5);
  const LanderSpec lander;  // 3 m base
  auto truth = ComputeLandingTruth(world, lander, SmallGrid());
  ASSERT_TRUE(truth) << truth.error().message;
  const BoxSpec& box = world.boxes.front();
  int wrong = 0, checked = 0;
  for (int r = 0; r < truth->safe.rows; ++r) {
    for (int c = 0; c < truth->safe.cols; ++c) {
      const double d = DistanceToBox(box, truth->CellCenter(r, c));
      const bool safe = truth->safe.at<unsigned char>(r, c) != 0;
      // The footprint touches the 0.5 m box exactly when d < 1.5 m (± one cell).
      if (d > 1.5 + 0.06) {
        wrong += safe ? 0 : 1;
        // Distance to the nearest unsafe cell: d − 1.5 to within a cell.
        EXPECT_NEAR(truth->distance_to_hazard_m.at<float>(r, c), d - 1.5, 0.08);
        ++checked;
      } else if (d < 1.5 - 0.06) {
        wrong += safe ? 1 : 0;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 70000);
  EXPECT_EQ(wrong, 0);
  EXPECT_NEAR(truth->height_m.at<float>(140, 140), 0.5, 1e-6);  // the box's centre cell
}

TEST(LandingTruth, ABoxBelowTheRoughnessLimitIsNoHazard) {
  auto truth = ComputeLandingTruth(WorldWithBox(0.10), LanderSpec{}, SmallGrid());
  ASSERT_TRUE(truth);
  EXPECT_EQ(truth->safe_cells(), 280 * 280);
  // Its roughness is real, just under the limit.
  double worst = 0;
  cv::minMaxLoc(truth->roughness_m, nullptr, &worst);
  EXPECT_GT(worst, 0.05);
  EXPECT_LT(worst, 0.10 + 1e-6);
}

TEST(LandingTruth, RampSlopeIsMeasuredAndLimited) {
  for (double slope_deg : {10.0, 20.0}) {
    World world;
    RampSpec ramp;
    ramp.size_m = Eigen::Vector2d(16.0, 10.0);
    ramp.slope_rad = DegToRad(slope_deg);
    world.ramps.push_back(ramp);
    TruthGrid grid;
    grid.size_m = 6.0;
    grid.cell_m = 0.05;
    auto truth = ComputeLandingTruth(world, LanderSpec{}, grid);
    ASSERT_TRUE(truth) << truth.error().message;
    const float slope = truth->slope_rad.at<float>(60, 60);
    EXPECT_NEAR(RadToDeg(static_cast<double>(slope)), slope_deg, 0.05);
    EXPECT_EQ(truth->safe.at<unsigned char>(60, 60) != 0, slope_deg < 15);
  }
}

TEST(LandingTruth, PixelsTakeTheTruthOfTheirGroundPoint) {
  const World world = WorldWithBox(0.5);
  auto truth = ComputeLandingTruth(world, LanderSpec{}, SmallGrid());
  ASSERT_TRUE(truth);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat points(1, 4, CV_32FC3);
  points.at<cv::Vec3f>(0, 0) = cv::Vec3f(1.0f, -2.0f, -0.5f);  // on the box
  points.at<cv::Vec3f>(0, 1) = cv::Vec3f(6.0f, -2.0f, 0.0f);   // 4.5 m north of it
  points.at<cv::Vec3f>(0, 2) = cv::Vec3f(nan, nan, nan);       // sky
  points.at<cv::Vec3f>(0, 3) = cv::Vec3f(50.0f, 0.0f, 0.0f);   // off the grid
  const ImageLandingTruth image = LandingTruthInImage(*truth, points);
  EXPECT_EQ(image.safe_u8.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(image.safe_u8.at<unsigned char>(0, 1), 255);
  EXPECT_NEAR(image.distance_to_hazard_m.at<float>(0, 1), 4.5 - 1.5, 0.08);
  EXPECT_EQ(image.safe_u8.at<unsigned char>(0, 2), 128);
  EXPECT_EQ(image.safe_u8.at<unsigned char>(0, 3), 128);
  EXPECT_TRUE(std::isnan(image.distance_to_hazard_m.at<float>(0, 3)));
}

TEST(LandingTruth, BadParametersAreNamed) {
  LanderSpec lander;
  lander.base_m = 0;
  auto a = ComputeLandingTruth(World{}, lander, SmallGrid());
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("lander base"), std::string::npos);
  TruthGrid grid = SmallGrid();
  grid.center_ne_m = Eigen::Vector2d(200, 0);
  auto b = ComputeLandingTruth(World{}, LanderSpec{}, grid);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("past the world"), std::string::npos);
  grid = SmallGrid();
  grid.cell_m = 0.001;
  EXPECT_FALSE(ComputeLandingTruth(World{}, LanderSpec{}, grid));
}

}  // namespace
}  // namespace palace::sim
