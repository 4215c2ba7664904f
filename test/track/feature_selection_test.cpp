#include "palace/track/feature_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "texture.hpp"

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

// Asphalt (a faint grain) with a bright painted line through it: asphalt's grain along the
// line's edge gives the largest small eigenvalue around, but NCC there is the line's and slides
// along it. Asked for isotropy, the selection takes the grain off the line instead.
cv::Mat AsphaltWithALine(int line_x0, int line_x1) {
  cv::Mat grain = testing::Texture(160, 120, 7), grey;
  grain.convertTo(grey, CV_8U, 0.15, 70);  // 73..105: a faint texture
  cv::Mat line = grey(cv::Rect(line_x0, 0, line_x1 - line_x0, 120));
  line += cv::Scalar(130);
  return grey;
}

TEST(FeatureSelection, AskedForIsotropyItTakesTheGrainOffAPaintedLine) {
  const cv::Mat grey = AsphaltWithALine(62, 66);
  const Eigen::Vector2d request(64, 60);
  auto plain = SelectFeature(grey, request, 21, 15);
  ASSERT_TRUE(plain) << plain.error().message;
  // Shi–Tomasi alone: a template holding the line (its centre within 10 px + the line's half).
  EXPECT_LE(std::abs(plain->pixel.x() - 63.5), 12.5);
  EXPECT_LT(plain->isotropy, 0.1);
  auto isotropic = SelectFeature(grey, request, 21, 15, 0.3, 1.0);
  ASSERT_TRUE(isotropic) << isotropic.error().message;
  EXPECT_GE(isotropic->isotropy, 0.3);
  EXPECT_GE(isotropic->min_eigenvalue, 1.0);
  EXPECT_GT(std::abs(isotropic->pixel.x() - 63.5), 12);  // the line is outside its template
  EXPECT_LE((isotropic->pixel.cast<double>() - request).norm(), 15);
  EXPECT_LT(isotropic->min_eigenvalue, plain->min_eigenvalue);
  // Isotropy asked for but too faint (below min_eigenvalue): Shi–Tomasi's best after all.
  auto faint = SelectFeature(grey, request, 21, 15, 0.3, 1e6);
  ASSERT_TRUE(faint);
  EXPECT_EQ(faint->pixel, plain->pixel);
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

TEST(FeatureSelection, RingFeaturesOffAPaintedLineComeFirst) {
  const cv::Mat grey = AsphaltWithALine(78, 82);
  const Eigen::Vector2d centre(80, 60);
  const auto plain = SelectRingFeatures(grey, centre, 20, 40, 21, 4, 21, 1.0);
  const auto isotropic = SelectRingFeatures(grey, centre, 20, 40, 21, 4, 21, 1.0, 0.3);
  ASSERT_EQ(plain.size(), 4u);
  ASSERT_EQ(isotropic.size(), 4u);
  EXPECT_LT(plain[0].isotropy, 0.1);  // the line's edge, the largest λ_min
  for (const FeatureCandidate& f : isotropic) {
    EXPECT_GE(f.isotropy, 0.3);
    EXPECT_GT(std::abs(f.pixel.x() - 79.5), 12);
  }
}

}  // namespace
}  // namespace palace::track
