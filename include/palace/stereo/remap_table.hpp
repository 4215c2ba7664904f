// Bilinear resampling through a fixed table, in integers: what cv::remap(INTER_LINEAR,
// BORDER_CONSTANT 0) does with float maps, with the maps' conversion done once instead of every
// call. cv::remap converts each row stripe of the maps to fixed point (1/32 px) in scratch it
// allocates at every call; here each output pixel's four weights are kept, so a frame allocates
// nothing (docs/stereo.md, "Allocation"). Bit-identical to OpenCV 4.6's (remap_table_test in
// integer_filters_test.cpp).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::stereo {

class RemapTable {
 public:
  RemapTable() = default;
  // map_x, map_y: CV_32FC1 of the output's size, output pixel → source pixel (as cv::remap's);
  // a source pixel whose 2×2 neighbourhood is wholly outside the source gives 0. The source
  // must be at least 2×2 and at most 32767 on a side (cv::remap's limit too).
  static Expected<RemapTable> Create(const cv::Mat& map_x, const cv::Mat& map_y, cv::Size source);

  // image: CV_8UC1 of source() size (any row step). out: created once at output() size.
  Status Apply(const cv::Mat& image, cv::Mat* out) const;

  cv::Size source() const { return m_source; }
  cv::Size output() const { return m_output; }
  bool empty() const { return m_taps.empty(); }

 private:
  // Source pixel (x, y) and the weights of it, its right, lower and lower-right neighbours, in
  // units of 2⁻¹⁵ (they sum to 2¹⁵ inside the source; taps outside it weigh 0, and (x, y) is
  // moved inside so that every read is).
  struct Tap {
    std::int16_t x, y;
    std::uint16_t w[4];
  };

  cv::Size m_source, m_output;
  std::vector<Tap> m_taps;
};

}  // namespace palace::stereo
