#include "palace/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "palace/sim/sensor_model.hpp"

namespace palace::sim {
namespace {

TEST(Trajectory, CsvRoundTripAndErrorsNameLineAndColumn) {
  HoverOptions o;
  o.duration_s = 1.0;
  auto hover = HoverTrajectory(o);
  ASSERT_TRUE(hover) << hover.error().message;
  EXPECT_EQ(hover->size(), 11u);
  auto parsed = ParseTrajectoryCsv(TrajectoryToCsv(*hover), "t.csv");
  ASSERT_TRUE(parsed) << parsed.error().message;
  ASSERT_EQ(parsed->size(), hover->size());
  for (std::size_t i = 0; i < hover->size(); ++i) {
    EXPECT_NEAR(((*parsed)[i].pose.p_inertial_m - (*hover)[i].pose.p_inertial_m).norm(), 0, 1e-5);
    EXPECT_NEAR((*parsed)[i].pose.attitude.roll_rad, (*hover)[i].pose.attitude.roll_rad, 1e-7);
  }
  const std::string header = "t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg\n";
  auto bad_number = ParseTrajectoryCsv(header + "0,0,0,-5,0,0,0\n0.1,0,0,x,0,0,0\n", "t.csv");
  ASSERT_FALSE(bad_number);
  EXPECT_NE(bad_number.error().message.find("t.csv: line 3: down_m"), std::string::npos)
      << bad_number.error().message;
  auto underground = ParseTrajectoryCsv(header + "0,0,0,2,0,0,0\n", "t.csv");
  ASSERT_FALSE(underground);
  EXPECT_NE(underground.error().message.find("D = 2"), std::string::npos);
  EXPECT_FALSE(ParseTrajectoryCsv(header + "0,0,0,-5,0,0,0\n0,0,0,-5,0,0,0\n", "t.csv"));
  EXPECT_FALSE(ParseTrajectoryCsv(header + "0,0,0,-5,0,0,0,9\n", "t.csv"));
  EXPECT_FALSE(ParseTrajectoryCsv("time,n,e,d\n", "t.csv"));
  EXPECT_FALSE(ParseTrajectoryCsv(header, "t.csv"));
}

TEST(Trajectory, HoverTurbulenceHasTheStatedSpreadAndIsReproducible) {
  HoverOptions o;
  o.duration_s = 600;
  o.seed = 4;
  auto a = HoverTrajectory(o);
  auto b = HoverTrajectory(o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(TrajectoryToCsv(*a), TrajectoryToCsv(*b));
  double sn = 0, sr = 0;
  for (const auto& s : *a) {
    sn += std::pow(s.pose.p_inertial_m.x() - o.center_ned_m.x(), 2);
    sr += std::pow(s.pose.attitude.roll_rad, 2);
  }
  const double n = static_cast<double>(a->size());
  // Medium turbulence: 0.25 m and 1.5° (long-run estimates of correlated noise: ±20 %).
  EXPECT_NEAR(std::sqrt(sn / n), 0.25, 0.05);
  EXPECT_NEAR(RadToDeg(std::sqrt(sr / n)), 1.5, 0.3);
  o.seed = 5;
  auto c = HoverTrajectory(o);
  ASSERT_TRUE(c);
  EXPECT_NE(TrajectoryToCsv(*a), TrajectoryToCsv(*c));
  o.turbulence.level = 0;
  auto calm = HoverTrajectory(o);
  ASSERT_TRUE(calm);
  EXPECT_EQ(calm->back().pose.p_inertial_m, o.center_ned_m);
}

TEST(Trajectory, GlideFollowsItsSlopeTowardTheTarget) {
  GlideOptions o;
  o.start_ned_m = Eigen::Vector3d(0, -40, -30);
  o.target_ne_m = Eigen::Vector2d(0, 5);
  o.glide_slope_rad = DegToRad(45);
  o.turbulence.level = 0;
  auto g = GlideSlopeTrajectory(o);
  ASSERT_TRUE(g) << g.error().message;
  const auto& first = g->front().pose;
  const auto& last = g->back().pose;
  EXPECT_NEAR(-first.p_inertial_m.z(), 30, 1e-9);
  EXPECT_NEAR(-last.p_inertial_m.z(), o.final_height_m, 1e-9);
  // On the 45° line through the target, approached from the west, facing east.
  for (const auto& s : *g) {
    const double horizontal = (s.pose.p_inertial_m.head<2>() - o.target_ne_m).norm();
    EXPECT_NEAR(horizontal, -s.pose.p_inertial_m.z(), 1e-6);
  }
  EXPECT_NEAR(first.attitude.yaw_rad, DegToRad(90), 1e-9);
  const double length = std::sqrt(2.0) * (30 - o.final_height_m);
  EXPECT_NEAR(g->back().t_s, length / o.speed_mps, 0.1);
  o.final_height_m = 40;
  EXPECT_FALSE(GlideSlopeTrajectory(o));
}

TEST(SensorModel, NoiseHasItsSigmaAndFollowsTheSeed) {
  cv::Mat grey(200, 200, CV_8UC1, cv::Scalar(100));
  cv::Mat a = grey.clone(), b = grey.clone(), c = grey.clone();
  const SensorModel sensor{1.0, 4.0};
  ApplySensorModel(sensor, 9, &a);
  ApplySensorModel(sensor, 9, &b);
  ApplySensorModel(sensor, 10, &c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0);
  cv::Scalar mean, sigma;
  cv::meanStdDev(a, mean, sigma);
  EXPECT_NEAR(mean[0], 100, 0.1);
  EXPECT_NEAR(sigma[0], 4.0, 0.1);
  cv::Mat bright = grey.clone();
  ApplySensorModel({2.0, 0.0}, 1, &bright);
  EXPECT_EQ(bright.at<unsigned char>(5, 5), 200);
  ApplySensorModel({3.0, 0.0}, 1, &bright);
  EXPECT_EQ(bright.at<unsigned char>(5, 5), 255);  // clipped
  EXPECT_FALSE(ValidateSensorModel({0.0, 1.0}));
  EXPECT_FALSE(ValidateSensorModel({1.0, -1.0}));
}

}  // namespace
}  // namespace palace::sim
