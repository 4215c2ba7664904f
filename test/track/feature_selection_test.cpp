#include "palace/track/feature_selection.hpp"

#include <gtest/gtest.h>

namespace palace::track {
namespace {

// R1: a corner (two gradient directions) beats an edge and a flat patch.
TEST(FeatureSelection, PicksTheCornerNotTheEdge) {
  cv::Mat grey(120, 120, CV_8UC1, cv::Scalar(100));
  grey(cv::Rect(70, 0, 50, 120)).setTo(180);  // a vertical edge at x = 70
  grey(cv::Rect(30, 30, 20, 20)).setTo(200);  // a square: corners at (30, 30) …
  auto f = SelectFeature(grey, Eigen::Vector2d(40, 40), 21, 15);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_GT(f->min_eigenvalue, 50);
  // The best template holds two of the square's sides, so its centre is near a corner.
  const Eigen::Vector2d p = f->pixel.cast<double>();
  EXPECT_LE((p - Eigen::Vector2d(40, 40)).norm(), 15);
  // Along the edge alone the smaller eigenvalue is zero.
  auto edge = SelectFeature(grey, Eigen::Vector2d(70, 100), 11, 3);
  ASSERT_TRUE(edge);
  EXPECT_LT(edge->min_eigenvalue, 1e-9);
}

TEST(FeatureSelection, RingFeaturesAreSeparatedAndInTheRing) {
  cv::Mat grey(160, 160, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 160; y += 16)
    for (int x = (y / 16) % 2 * 8; x < 160; x += 16)
      grey(cv::Rect(x, y, 8, 8)).setTo(255);
  const auto ring = SelectRingFeatures(grey, Eigen::Vector2d(80, 80), 20, 40, 21, 6, 21, 10);
  ASSERT_EQ(ring.size(), 6u);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const double d = (ring[i].pixel.cast<double>() - Eigen::Vector2d(80, 80)).norm();
    EXPECT_GE(d, 20);
    EXPECT_LE(d, 40);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((ring[i].pixel - ring[j].pixel).cast<double>().norm(), 21);
  }
}

}  // namespace
}  // namespace palace::track
