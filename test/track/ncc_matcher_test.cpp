#include "palace/track/ncc_matcher.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "texture.hpp"

namespace palace::track {
namespace {

// R2: the score is OpenCV's TM_CCOEFF_NORMED, on random windows and templates.
TEST(NccMatcher, ScoresEqualOpenCvCcoeffNormed) {
  cv::RNG rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const cv::Mat image = testing::Texture(200, 160, 100 + trial, trial % 2 ? 0.8 : 2.0);
    const int side = 2 * rng.uniform(2, 15) + 1;       // 5 … 29
    const int search = side + 2 * rng.uniform(3, 40);  // odd, larger
    const Eigen::Vector2i centre(rng.uniform(0, 200), rng.uniform(0, 160));
    const cv::Rect tr(rng.uniform(0, 200 - side), rng.uniform(0, 160 - side), side, side);
    cv::Mat tmpl_f;
    image(tr).convertTo(tmpl_f, CV_32F);
    NccMatcher m;
    m.SetTemplate(tmpl_f.ptr<float>(), side);
    NccPeak peak;
    if (!m.Match(image, centre, search, &peak)) continue;
    const Eigen::Vector2i o = m.score_origin_px();
    const cv::Rect window(o.x() - side / 2, o.y() - side / 2, m.score_cols() + side - 1,
                          m.score_rows() + side - 1);
    cv::Mat expected;
    cv::matchTemplate(image(window), image(tr), expected, cv::TM_CCOEFF_NORMED);
    ASSERT_EQ(expected.rows, m.score_rows());
    ASSERT_EQ(expected.cols, m.score_cols());
    double worst = 0;
    for (int r = 0; r < expected.rows; ++r)
      for (int c = 0; c < expected.cols; ++c)
        worst = std::max(worst, std::abs(double{expected.at<float>(r, c)} -
                                         double{m.scores()[r * m.score_stride() + c]}));
    EXPECT_LT(worst, 1e-4) << "trial " << trial << " side " << side << " search " << search;
    double best = 0;
    cv::Point loc;
    cv::minMaxLoc(expected, nullptr, &best, nullptr, &loc);
    EXPECT_NEAR(peak.score, best, 1e-4);
  }
}

// The window is clipped to the image; off the image nothing is scored.
TEST(NccMatcher, ClipsTheWindowToTheImage) {
  const cv::Mat image = testing::Texture(100, 80, 3);
  cv::Mat tmpl_f;
  image(cv::Rect(0, 0, 21, 21)).convertTo(tmpl_f, CV_32F);
  NccMatcher m;
  m.SetTemplate(tmpl_f.ptr<float>(), 21);
  NccPeak peak;
  ASSERT_TRUE(m.Match(image, Eigen::Vector2i(5, 5), 81, &peak));
  EXPECT_EQ(peak.integer_px, Eigen::Vector2i(10, 10));
  EXPECT_NEAR(peak.score, 1.0, 1e-5);
  EXPECT_FALSE(m.Match(image, Eigen::Vector2i(-200, 5), 81, &peak));
}

// The quadratic's maximum is found exactly for a quadratic.
TEST(QuadraticPeakOffset, ExactForAQuadratic) {
  const double x0 = 0.3, y0 = -0.2;
  float s[9];
  for (int r = -1; r <= 1; ++r)
    for (int c = -1; c <= 1; ++c)
      s[(r + 1) * 3 + c + 1] = static_cast<float>(
          1 - (c - x0) * (c - x0) - 0.5 * (r - y0) * (r - y0) + 0.2 * (c - x0) * (r - y0));
  const Eigen::Vector2d d = QuadraticPeakOffset(s);
  EXPECT_NEAR(d.x(), x0, 1e-5);
  EXPECT_NEAR(d.y(), y0, 1e-5);
}

}  // namespace
}  // namespace palace::track
