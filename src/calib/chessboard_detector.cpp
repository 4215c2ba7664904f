// Chessboard detection: OpenCV's quad-based detector, with the sector-based detector as a
// fallback for views the first one misses, then corner refinement.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "board_detector_internal.hpp"

namespace palace::calib::internal {

namespace {

// The shortest distance between corners adjacent in a row or a column, pixels.
double MinCornerSpacing(const std::vector<cv::Point2f>& corners, int cols, int rows) {
  double spacing = std::numeric_limits<double>::infinity();
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const cv::Point2f& p = corners[static_cast<std::size_t>(row * cols + col)];
      if (col + 1 < cols) {
        const cv::Point2f d = corners[static_cast<std::size_t>(row * cols + col + 1)] - p;
        spacing = std::min(spacing, std::hypot(static_cast<double>(d.x), static_cast<double>(d.y)));
      }
      if (row + 1 < rows) {
        const cv::Point2f d = corners[static_cast<std::size_t>((row + 1) * cols + col)] - p;
        spacing = std::min(spacing, std::hypot(static_cast<double>(d.x), static_cast<double>(d.y)));
      }
    }
  }
  return spacing;
}

std::vector<Eigen::Vector2d> ToEigen(const std::vector<cv::Point2f>& corners) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(corners.size());
  for (const cv::Point2f& c : corners) {
    points.emplace_back(static_cast<double>(c.x), static_cast<double>(c.y));
  }
  return points;
}

}  // namespace

Expected<std::vector<Eigen::Vector2d>> DetectChessboardCorners(const cv::Mat& image_u8,
                                                               const BoardSpec& spec) {
  const cv::Size pattern(spec.cols, spec.rows);
  const std::size_t count = static_cast<std::size_t>(spec.feature_count());
  std::vector<cv::Point2f> corners;
  // The fast check is essential, not an optimisation: without it the quad search takes
  // minutes on a textured megapixel image that shows no board.
  bool found =
      cv::findChessboardCorners(
          image_u8, pattern, corners,
          cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK) &&
      corners.size() == count;
  if (!found) {
    // The sector-based detector copes with blur, noise and strong perspective better.
    corners.clear();
    found = cv::findChessboardCornersSB(image_u8, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE) &&
            corners.size() == count;
  }
  if (!found) {
    return MakeError(ErrorCode::kNotFound, "no " + std::to_string(spec.cols) + "x" +
                                               std::to_string(spec.rows) +
                                               " chessboard (inner corners) found in the image");
  }
  // The refinement window must stay inside the corner's own four squares: about a third of
  // the shortest corner spacing (OpenCV's customary 11x11 at about 15 px squares), capped at
  // 17x17: larger windows gain little and reach further into lens distortion.
  const double spacing = MinCornerSpacing(corners, spec.cols, spec.rows);
  const int half = std::clamp(static_cast<int>(std::floor(0.35 * spacing)), 2, 8);
  cv::cornerSubPix(image_u8, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 1e-3));
  return ToEigen(corners);
}

}  // namespace palace::calib::internal
