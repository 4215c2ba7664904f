#include "palace/slad/range_noise_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "palace/sim/stereo_rig.hpp"
#include "palace/slad/elevation_map.hpp"

namespace palace::slad {
namespace {

constexpr double kRigFocalBaseline = 520;  // the default rig: f = 520 px, b = 1 m

// Flat ground 12 m below the default rig's left camera (30° from vertical) with Gaussian
// disparity noise of sigma_px on every pixel; the left part of the image (rough_fraction of its
// columns) is rough ground instead, steps of up to ±0.3 m over 0.3 m squares; and a share of
// outliers, disparities off by 2–8 px.
cv::Mat NoisyRangeMap(const camera::CahvorModel& model, const cv::Mat& rays, double sigma_px,
                      double rough_fraction, double outlier_fraction) {
  ViewGeometry view;
  view.camera_pitch_rad = DegToRad(-60);
  const Eigen::Matrix3d R = view.RLevelFromRig();
  const Eigen::Vector3d axis = model.A().normalized();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, sigma_px);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat range(rays.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < rays.rows; ++y)
    for (int x = 0; x < rays.cols; ++x) {
      const cv::Vec3f& d = rays.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d ray(d[0], d[1], d[2]);
      const Eigen::Vector3d level = R * ray;
      if (!(level.z() > 0.05)) continue;
      double down = 12;
      const Eigen::Vector3d p = (12 / level.z()) * level;
      if (x < rough_fraction * rays.cols) {
        const auto cell = static_cast<std::uint32_t>(std::floor(p.x() / 0.3) * 7919 +
                                                     std::floor(p.y() / 0.3) * 104729);
        down -= 0.3 * (static_cast<double>(std::minstd_rand(cell)() % 1000) / 500.0 - 1.0);
      }
      const double r = down / level.z();
      const double depth = r * ray.dot(axis);
      double disparity = kRigFocalBaseline / depth + noise(rng);
      if (u(rng) < outlier_fraction) disparity += (u(rng) < 0.5 ? -1 : 1) * (2 + 6 * u(rng));
      if (disparity > 1)
        range.at<float>(y, x) = static_cast<float>(r * (kRigFocalBaseline / depth) / disparity);
    }
  return range;
}

// Per-pixel noise of 0.05–0.3 px is found within 15 %, with a third of the view rough and 2 %
// outliers: rough ground and wild disparities do not count as noise.
TEST(RangeNoiseEstimate, FindsThePerPixelDisparityNoiseOverRoughGroundAndOutliers) {
  const auto rig = sim::DefaultStereoRig();
  cv::Mat rays;
  ASSERT_TRUE(UnitRays(rig.left, &rays));
  for (const double sigma : {0.05, 0.1, 0.3}) {
    const cv::Mat range = NoisyRangeMap(rig.left, rays, sigma, 1.0 / 3, 0.02);
    auto e = EstimateDisparityNoise(range, rays, rig.left.A(), kRigFocalBaseline);
    ASSERT_TRUE(e) << e.error().message;
    EXPECT_GT(e->blocks, 1000);
    EXPECT_NEAR(e->disparity_sigma_px / sigma, 1.0, 0.15) << sigma;
    std::printf("[noise] per-pixel sigma %.2f px: estimated %.3f px over %d blocks\n", sigma,
                e->disparity_sigma_px, e->blocks);
  }
}

TEST(RangeNoiseEstimate, TooLittleDataIsNoEstimateAndBadInputsAreNamed) {
  const auto rig = sim::DefaultStereoRig();
  cv::Mat rays;
  ASSERT_TRUE(UnitRays(rig.left, &rays));
  const cv::Mat holes(rays.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  auto none = EstimateDisparityNoise(holes, rays, rig.left.A(), kRigFocalBaseline);
  ASSERT_TRUE(none);
  EXPECT_TRUE(std::isnan(none->disparity_sigma_px));
  EXPECT_EQ(none->blocks, 0);
  auto small = EstimateDisparityNoise(cv::Mat(10, 10, CV_32FC1, cv::Scalar(5)), rays, rig.left.A(),
                                      kRigFocalBaseline);
  ASSERT_FALSE(small);
  EXPECT_NE(small.error().message.find("rays"), std::string::npos);
  auto fb = EstimateDisparityNoise(holes, rays, rig.left.A(), 0);
  ASSERT_FALSE(fb);
  EXPECT_NE(fb.error().message.find("f·b"), std::string::npos);
}

}  // namespace
}  // namespace palace::slad
