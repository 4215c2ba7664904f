// The two 8-bit smoothing filters of the stereo front end, in integers and in buffers kept by
// the caller, so that a frame after the first allocates nothing (docs/stereo.md, "Allocation").
// OpenCV's cv::GaussianBlur and cv::pyrDown give the same pixels, but each call builds its
// filter objects and row buffers on the heap.
//
// Both are bit-identical to OpenCV 4.6's, and tested so (integer_filters_test.cpp): the sums are
// exact integers, so only the kernels and the final rounding have to agree.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace palace::stereo {

// cv::GaussianBlur(in, out, Size(), σ, σ, BORDER_REPLICATE) of an 8-bit image: the kernel of
// ⌊6σ + 1⌉ | 1 taps (OpenCV's 8-bit size rule), quantised to 8 fraction bits with its error
// diffused from the tails inward and the centre tap taking what is left, so the taps sum to 256
// exactly; rows then columns in exact integers; the result rounded once, (Σ + 2¹⁵) >> 16. A
// region of a larger image is filtered as a whole image (OpenCV's BORDER_ISOLATED).
class GaussianBlur8u {
 public:
  // sigma_px in [0.3, 5] (the prefilter's range; checked by the caller).
  explicit GaussianBlur8u(double sigma_px = 1.0);
  // in: CV_8UC1, non-empty. out: CV_8UC1 of in's size (created once).
  void Apply(const cv::Mat& in, cv::Mat* out);

  double sigma_px() const { return m_sigma_px; }
  // The quantised taps, which sum to 256.
  const std::vector<std::int32_t>& taps() const { return m_taps; }

 private:
  double m_sigma_px;
  std::vector<std::int32_t> m_taps;
  // One row's column pass (8 fraction bits, ≤ 255·256; padded by the edges) and row sums.
  std::vector<std::uint16_t> m_column;
  std::vector<std::uint32_t> m_sums;
  std::vector<const std::uint8_t*> m_row_pointers;
};

// cv::pyrDown(in, out) of an 8-bit image: the 5-tap kernel [1 4 6 4 1]/16 along rows and columns
// at every second pixel, BORDER_REFLECT_101, (Σ + 128) >> 8, out ⌈w/2⌉ × ⌈h/2⌉. column: scratch
// kept between calls.
void PyrDown8u(const cv::Mat& in, cv::Mat* out, std::vector<std::uint16_t>* column);

}  // namespace palace::stereo
