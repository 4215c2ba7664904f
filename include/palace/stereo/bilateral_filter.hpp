// The bilateral prefilter's smoothing (prefilter.hpp), in buffers kept between calls, so that a
// frame after the first allocates nothing (docs/stereo.md, "Allocation"): cv::bilateralFilter
// sets up its weight tables, a bordered copy of the image and its parallel bodies at every call
// (~490 heap allocations a frame at 640×480).
//
// OpenCV 4.6's rules for an 8-bit grey image (bilateralFilter(in, out, −1, σ_range, σ_space,
// BORDER_REPLICATE)): radius ⌊1.5 σ_space⌉ (at least 1), the taps of the disk |offset| ≤ radius
// in row order, weights exp(−r²/2σ_space²) · exp(−Δ²/2σ_range²) from float tables (Δ the grey
// difference to the centre), and out = ⌊Σ w·v / Σ w⌉. A region of a larger image is filtered as a
// whole image (OpenCV's BORDER_ISOLATED). The sums are floats added tap by tap;
// OpenCV's vector code fuses some of them (FMA) and groups taps, so a result that falls within a
// rounding of a half grey level can come out one level apart (tested: never more, and on under 1 %
// of pixels).
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/stereo/band_threads.hpp"

namespace palace::stereo {

class BilateralFilter8u {
 public:
  // sigma_space_px, sigma_range_dn > 0 (checked by the caller, ValidatePrefilter).
  explicit BilateralFilter8u(double sigma_space_px = 4.0, double sigma_range_dn = 20.0);
  // in: CV_8UC1, non-empty. out: CV_8UC1 of in's size (created once), not in itself. threads:
  // 1..64, bands of rows in parallel (the same pixels on any number).
  void Apply(const cv::Mat& in, cv::Mat* out, int threads = 1);

  double sigma_space_px() const { return m_sigma_space_px; }
  double sigma_range_dn() const { return m_sigma_range_dn; }
  int radius_px() const { return m_radius; }

 private:
  double m_sigma_space_px, m_sigma_range_dn;
  int m_radius;
  std::array<float, 256> m_range_weight;  // by |Δ|
  std::vector<float> m_space_weight;      // by tap
  std::vector<int> m_tap_x, m_tap_y;
  cv::Mat m_padded;  // the image with `radius` replicated pixels on every side
  struct Band {      // one band's scratch for its current row
    std::vector<const std::uint8_t*> rows;  // each tap's first pixel
    std::vector<float> sum, weight;
  };
  std::vector<Band> m_bands;
  BandThreads m_threads;
};

}  // namespace palace::stereo
