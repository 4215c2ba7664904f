#include "palace/slad/grid_filters.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace palace::slad::detail {
namespace {

cv::Mat RandomMask(int rows, int cols, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(fraction);
  cv::Mat m(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m.at<std::uint8_t>(r, c) = on(rng) ? 1 : 0;
  return m;
}

// What the hazard maps computed before: OpenCV's exact transform of the map padded by a ring of
// hazard, in metres.
cv::Mat OpenCvDistance(const cv::Mat& hazard, double cell_m) {
  cv::Mat padded, clear, distance;
  cv::copyMakeBorder(hazard, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(1));
  cv::compare(padded, 0, clear, cv::CMP_EQ);
  cv::distanceTransform(clear, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return distance(cv::Rect(1, 1, hazard.cols, hazard.rows)) * cell_m;
}

TEST(GridFilters, DistanceToHazardIsOpenCvsExactTransform) {
  DistanceScratch scratch;
  cv::Mat ours;
  int cases = 0;
  for (const auto& [rows, cols, fraction] : {std::tuple{17, 17, 0.05},
                                             {64, 64, 0.002},
                                             {40, 90, 0.02},
                                             {33, 33, 0.0},
                                             {9, 9, 1.0},
                                             {200, 200, 0.0005}}) {
    const cv::Mat hazard = RandomMask(rows, cols, fraction, static_cast<unsigned>(rows * cols));
    DistanceToHazard(hazard, 0.07, &ours, &scratch);
    const cv::Mat theirs = OpenCvDistance(hazard, 0.07);
    ASSERT_EQ(ours.size(), hazard.size());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        ASSERT_NEAR(ours.at<float>(r, c), theirs.at<float>(r, c), 1e-5)
            << rows << "x" << cols << " at (" << r << ", " << c << ")";
    ++cases;
  }
  EXPECT_EQ(cases, 6);
}

TEST(GridFilters, DistanceCountsTheOutsideAsHazard) {
  // No hazard inside: each cell's distance is to the ring just outside, in cells × cell_m.
  const cv::Mat clear(5, 8, CV_8UC1, cv::Scalar(0));
  DistanceScratch scratch;
  cv::Mat d;
  DistanceToHazard(clear, 0.5, &d, &scratch);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 8; ++c) {
      const int cells = std::min(std::min(r + 1, 5 - r), std::min(c + 1, 8 - c));
      EXPECT_FLOAT_EQ(d.at<float>(r, c), 0.5f * static_cast<float>(cells));
    }
}

TEST(GridFilters, DilateSquareIsOpenCvsDilation) {
  cv::Mat ours, row_any;
  std::vector<int> counts;
  for (int half : {0, 1, 3, 20}) {
    const cv::Mat src = RandomMask(37, 51, 0.01, static_cast<unsigned>(half + 3));
    DilateSquare(src, half, &ours, &row_any, &counts);
    cv::Mat theirs;
    cv::dilate(src, theirs,
               cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * half + 1, 2 * half + 1)),
               cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << "half " << half;
  }
}

TEST(GridFilters, Mean3x3IsOpenCvsReplicatedBlur) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  cv::Mat src(23, 31, CV_32FC1);
  for (int r = 0; r < src.rows; ++r)
    for (int c = 0; c < src.cols; ++c)
      src.at<float>(r, c) = u(rng);
  cv::Mat ours, theirs;
  Mean3x3(src, &ours);
  cv::blur(src, theirs, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  EXPECT_LT(cv::norm(ours, theirs, cv::NORM_INF), 1e-6);
}

}  // namespace
}  // namespace palace::slad::detail
