// Disparity along rectified rows (thesis §2.1.2, step four): a matching cost summed over a
// square window (census or SAD, below), decided per pixel by winner-take-all (block matching)
// or after semi-global smoothing, then the tests that turn doubtful matches into holes rather
// than guesses:
//   texture      the window's mean prefilter response is too weak to match (flat regions);
//   uniqueness   the best cost is not clearly below the best cost ≥ 2 disparities away;
//   left–right   the right image's best match for the matched pixel does not come back;
//   speckle      small islands of disparity unlike their surroundings.
// Sub-pixel disparity from the equiangular (V) fit of the three costs around the minimum.
//
// Disparity convention: left pixel (x, y) matches right pixel (x − d, y); invalid pixels are NaN.
// Cost rows are aggregated incrementally (column sums slide down, window sums slide right), with
// the disparity axis innermost and contiguous, in vector kernels built for AVX-512, AVX2 and SSE2
// and chosen by the CPU's features at run time (one binary, bit-identical results). Buffers are
// allocated once per image size.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/stereo/band_threads.hpp"

namespace palace::stereo {

// kBlock: winner-take-all on the window costs (JPL's and OpenCV StereoBM's method).
// kSemiGlobal: the window costs smoothed along five 1-D paths per pixel (left→right,
// right→left, and down from the row above straight and diagonally: Hirschmüller's semi-global
// matching in one streaming top-to-bottom pass), penalty p1 for a 1-pixel disparity change between
// neighbours and p2 for a larger jump. The same hole tests follow.
enum class MatchMode { kBlock, kSemiGlobal };

// The per-pixel matching cost summed over the window:
//   kSad     |left − right| of the prefiltered images (JPL's LoG + SAD);
//   kCensus  Hamming distance of 5×5 census signatures of the raw images (each bit: is this
//            neighbour darker than the centre), which no gain, offset or monotonic response
//            difference between the cameras changes (Zabih & Woodfill 1994).
enum class MatchCost { kSad, kCensus };

struct MatchOptions {
  MatchMode mode = MatchMode::kSemiGlobal;
  MatchCost cost = MatchCost::kCensus;
  int max_disparity = 96;       // searched: 0 .. max_disparity − 1; multiple of 16, 16..256
  int window_px = 5;            // odd, 3..15
  int uniqueness_pct = 10;      // best · (1 + pct/100) must stay below the runner-up
  int texture_threshold = 2;    // minimum mean |LoG response| in the window, grey levels
  int lr_max_diff_px = 1;       // left–right consistency tolerance; < 0 disables the test
  int speckle_window_px = 100;  // islands smaller than this (pixels) are removed; 0 disables
  double speckle_range_px = 2;  // ... where disparity varies by at most this
  int threads = 1;              // threads taking the row bands; the result is the same for any
  // Semi-global penalties in window-cost units; 0: by the cost's scale over the n×n window,
  // census (≤ 24 per pixel) 2·n² and 16·n², SAD (≤ 2·cap per pixel) 8·n² and 32·n².
  int p1 = 0, p2 = 0;
  // Semi-global paths: 5 (left→right, right→left, and down straight and both diagonals) or 3
  // (without the diagonals, as OpenCV's SGBM 3WAY).
  int paths = 5;
};

Status ValidateMatchOptions(const MatchOptions& options);

class DisparityMatcher {
 public:
  static Expected<DisparityMatcher> Create(const MatchOptions& options);

  // left, right: prefiltered CV_8UC1 images of one size, rectified (rows aligned); the texture
  // test reads the left one. left_raw, right_raw: the same images before prefiltering, needed
  // for the census cost, which reads no prefiltered right image (so the pipelines pass the raw
  // one as right and skip its prefilter). disparity: CV_32FC1, NaN where invalid. Reuses its
  // buffers across calls of one size.
  Status Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity,
                 const cv::Mat* left_raw = nullptr, const cv::Mat* right_raw = nullptr);

  const MatchOptions& options() const { return m_options; }

 private:
  struct BandBuffers {
    std::vector<unsigned short> colsum, cost, path_sum;
    std::vector<std::uint8_t> cost_ring;  // the window's per-pixel cost rows, (2r + 1) × W × D
    // Semi-global state (matching_kernels.hpp): rows from above, their minima, the two
    // horizontal path rows and the restart row.
    std::vector<unsigned short> top[2], top_min[2], horizontal, zero;
    std::vector<unsigned short> right_cost, right_d;  // right-image best matches of the row
    std::vector<std::uint8_t> padded_row;             // right row with D leading zeros
    std::vector<std::uint32_t> census_row;            // the same for census signatures
    std::vector<std::int32_t> best_k;                 // winner-take-all per pixel of the row
    std::vector<std::uint32_t> best, second;
  };
  // Rows [y_begin, y_end), the semi-global paths started at y_warm ≤ y_begin.
  void ComputeBand(const cv::Mat& left, const cv::Mat& right, int y_warm, int y_begin, int y_end,
                   BandBuffers* buffers, cv::Mat* disparity) const;
  void DecideRow(int y, const std::uint16_t* score, const std::uint16_t* right_d,
                 const BandBuffers& buffers, cv::Mat* disparity) const;
  MatchOptions m_options;
  cv::Mat m_texture;  // CV_32F window sums of |response − 128|
  std::vector<BandBuffers> m_bands;
  cv::Mat m_fixed;                            // CV_16S disparity × 16 for the speckle filter
  cv::Mat m_census[2];                        // CV_32SC1 census signatures
  cv::Mat m_census_border, m_speckle_buffer;  // scratch, reused
  std::vector<std::int32_t> m_texture_columns, m_texture_row;  // scratch, reused
  BandThreads m_threads;
};

}  // namespace palace::stereo
