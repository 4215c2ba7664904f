// The hazard maps' grid operations, written for the flight loop: each works in buffers the
// caller keeps (HazardMaps), so a frame after the first allocates nothing. OpenCV's
// distanceTransform, dilate and blur, which these replace, set up filter objects and buffers on
// the heap at every call (24 allocations a frame on one thread, 152 on OpenCV's thread pool).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace palace::slad::detail {

// Buffers of DistanceToHazard, kept between frames.
struct DistanceScratch {
  std::vector<float> column_sq;      // squared distance along each column, N × N
  std::vector<int> nearest;          // per column: the last hazard row seen
  std::vector<int> vertex;           // lower envelope: the parabolas' positions
  std::vector<double> bound;         // and where each takes over
  std::vector<double> row;           // one row's squared column distances, with the border's zeros
  std::vector<double> half_inverse;  // 1 / (2d)
};

// Euclidean distance, in metres, from each cell centre to the nearest hazard cell centre
// (hazard: CV_8UC1, non-zero = hazard), the ring of cells just outside the grid counting as
// hazard (unseen is unsafe). Exact: along each column by two scans, then along each row the
// lower envelope of parabolas of Felzenszwalb & Huttenlocher ("Distance transforms of sampled
// functions", 2012), as OpenCV's DIST_MASK_PRECISE. distance_m: CV_32FC1 of the grid's size.
void DistanceToHazard(const cv::Mat& hazard, double cell_m, cv::Mat* distance_m,
                      DistanceScratch* scratch);

// dst(r, c) = 1 where any src cell within the (2·half + 1)² square round (r, c) is non-zero,
// else 0 (cells beyond the grid are zero): a dilation by a square, as two running counts.
// src, dst: CV_8UC1; row_any: CV_8UC1 scratch of the same size; counts: scratch.
void DilateSquare(const cv::Mat& src, int half, cv::Mat* dst, cv::Mat* row_any,
                  std::vector<int>* counts);

// The mean of each cell's 3 × 3 neighbourhood, the border replicated (§2.1.3's smoothing of the
// cost map). src, dst: CV_32FC1; dst must not be src.
void Mean3x3(const cv::Mat& src, cv::Mat* dst);

}  // namespace palace::slad::detail
