#include "palace/slad/window_moments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <random>

namespace palace::slad::detail {
namespace {

// A grid of rough elevations (metres, far from zero as a real map's are) with unknown cells
// scattered and in a block, so that windows see every mix of known and unknown.
cv::Mat RoughGridWithHoles(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> height(-30.0f, -28.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  cv::Mat z(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const bool hole = u(rng) < 0.15f || (r > n / 3 && r < n / 2 && c > n / 4 && c < n / 2);
      z.at<float>(r, c) = hole ? std::numeric_limits<float>::quiet_NaN() : height(rng);
    }
  return z;
}

// The nine moments of one window by brute force: 1, v, x, y, xx, xy, yy, xv, yv over its known
// cells, x and y from the grid's centre, v from z_ref.
void BruteForce(const cv::Mat& z, double z_ref, int r0, int c0, int half, double m[9]) {
  const int n = z.rows;
  const double centre = 0.5 * (n - 1);
  for (int k = 0; k < 9; ++k)
    m[k] = 0;
  for (int r = r0 - half; r <= r0 + half; ++r)
    for (int c = c0 - half; c <= c0 + half; ++c) {
      if (r < 0 || c < 0 || r >= n || c >= n) continue;
      const float zc = z.at<float>(r, c);
      if (!std::isfinite(zc)) continue;
      const double x = c - centre, y = r - centre, v = double{zc} - z_ref;
      const double add[9] = {1, v, x, y, x * x, x * y, y * y, x * v, y * v};
      for (int k = 0; k < 9; ++k)
        m[k] += add[k];
    }
}

TEST(WindowMoments, EqualsBruteForceSumsForEveryWindowAndCell) {
  const int n = 41;
  const cv::Mat z = RoughGridWithHoles(n, 7);
  const double z_ref = -29.0;
  // A window wider than half the grid, a small one, and a count-and-Σv one.
  const MomentWindow windows[3] = {{25, kPlaneMoments}, {3, kPlaneMoments}, {1, 2}};
  WindowMoments sums;
  sums.Start(z, z_ref, windows, 3);
  int rows = 0;
  while (sums.Next()) {
    const int r = sums.row();
    ASSERT_EQ(r, rows);
    ++rows;
    for (int w = 0; w < 3; ++w)
      for (int c = 0; c < n; ++c) {
        double m[9];
        BruteForce(z, z_ref, r, c, windows[w].half, m);
        for (int k = 0; k < windows[w].moments; ++k)
          ASSERT_NEAR(sums.Sums(w, k)[c], m[k], 1e-6 * (1 + std::abs(m[k])))
              << "window " << w << " moment " << k << " at (" << r << ", " << c << ")";
      }
  }
  EXPECT_EQ(rows, n);
  EXPECT_FALSE(sums.Next());
}

TEST(WindowMoments, NothingDriftsDownAFullSizeGrid) {
  // 400 rows of adds and takes: the last rows' sums must still be the brute force's.
  const int n = 400;
  const cv::Mat z = RoughGridWithHoles(n, 11);
  const MomentWindow windows[2] = {{20, kPlaneMoments}, {6, kPlaneMoments}};
  WindowMoments sums;
  sums.Start(z, -28.7, windows, 2);
  while (sums.Next()) {
    const int r = sums.row();
    if (r != 0 && r != 233 && r != n - 21 && r != n - 1) continue;
    for (int w = 0; w < 2; ++w)
      for (int c : {0, 5, 199, 377, n - 1}) {
        double m[9];
        BruteForce(z, -28.7, r, c, windows[w].half, m);
        for (int k = 0; k < kPlaneMoments; ++k)
          ASSERT_NEAR(sums.Sums(w, k)[c], m[k], 1e-6 * (1 + std::abs(m[k])))
              << "window " << w << " moment " << k << " at (" << r << ", " << c << ")";
      }
  }
}

TEST(WindowMoments, RestartsCleanOnANewGrid) {
  // The second grid must not inherit the first's column sums.
  const MomentWindow windows[1] = {{2, kPlaneMoments}};
  WindowMoments sums;
  const cv::Mat first = RoughGridWithHoles(17, 1);
  sums.Start(first, 0.0, windows, 1);
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(sums.Next());
  const cv::Mat second = RoughGridWithHoles(17, 2);
  sums.Start(second, -29.0, windows, 1);
  while (sums.Next()) {
    for (int c = 0; c < 17; ++c) {
      double m[9];
      BruteForce(second, -29.0, sums.row(), c, 2, m);
      for (int k = 0; k < kPlaneMoments; ++k)
        ASSERT_NEAR(sums.Sums(0, k)[c], m[k], 1e-6 * (1 + std::abs(m[k])));
    }
  }
}

TEST(WindowMoments, AnAllUnknownGridSumsToZero) {
  const cv::Mat z(9, 9, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const MomentWindow windows[1] = {{2, kPlaneMoments}};
  WindowMoments sums;
  sums.Start(z, 0.0, windows, 1);
  while (sums.Next())
    for (int k = 0; k < kPlaneMoments; ++k)
      for (int c = 0; c < 9; ++c)
        ASSERT_EQ(sums.Sums(0, k)[c], 0.0f);
}

}  // namespace
}  // namespace palace::slad::detail
