// Disparity by block matching along rectified rows (thesis §2.1.2, step four): sum of absolute
// differences of prefiltered images over a square window, winner-take-all over
// [0, max_disparity), then the tests that turn doubtful matches into holes rather than guesses:
//   texture      the window's mean prefilter response is too weak to match (flat regions);
//   uniqueness   the best cost is not clearly below the best cost ≥ 2 disparities away;
//   left–right   the right image's best match for the matched pixel does not come back;
//   speckle      small islands of disparity unlike their surroundings.
// Sub-pixel disparity from the equiangular (V) fit of the three costs around the minimum, which
// suits SAD's V-shaped cost better than a parabola.
//
// Disparity convention: left pixel (x, y) matches right pixel (x − d, y); invalid pixels are NaN.
// Cost rows are aggregated incrementally (column sums slide down, window sums slide right), with
// the disparity axis innermost and contiguous so the compiler vectorises it (AVX2 where the CPU
// has it, SSE2 otherwise: one binary). Buffers are allocated once per image size.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::stereo {

struct BlockMatchOptions {
  int max_disparity = 96;       // searched: 0 .. max_disparity − 1; multiple of 16, 16..256
  int window_px = 9;            // odd, 3..15
  int uniqueness_pct = 10;      // best · (1 + pct/100) must stay below the runner-up
  int texture_threshold = 4;    // minimum mean |prefilter response| in the window, grey levels
  int lr_max_diff_px = 1;       // left–right consistency tolerance; < 0 disables the test
  int speckle_window_px = 100;  // islands smaller than this (pixels) are removed; 0 disables
  double speckle_range_px = 2;  // ... where disparity varies by at most this
  int threads = 1;              // row bands computed in parallel
};

Status ValidateBlockMatch(const BlockMatchOptions& options);

class BlockMatcher {
 public:
  static Expected<BlockMatcher> Create(const BlockMatchOptions& options);

  // left, right: prefiltered CV_8UC1 images of one size, rectified (rows aligned).
  // disparity: CV_32FC1, NaN where invalid. Reuses its buffers across calls of one size.
  Status Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity);

  const BlockMatchOptions& options() const { return m_options; }

 private:
  struct Band;
  void ComputeBand(const cv::Mat& left, const cv::Mat& right, int y_begin, int y_end,
                   std::vector<unsigned short>* colsum, std::vector<unsigned>* right_best,
                   std::vector<unsigned short>* window_cost, cv::Mat* disparity) const;
  BlockMatchOptions m_options;
  cv::Mat m_texture;  // CV_32S window sums of |response|
  std::vector<std::vector<unsigned short>> m_colsum, m_cost;
  std::vector<std::vector<unsigned>> m_right_best;
  cv::Mat m_fixed;  // CV_16S disparity × 16 for the speckle filter
};

}  // namespace palace::stereo
