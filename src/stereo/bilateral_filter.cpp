#include "palace/stereo/bilateral_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "simd_targets.hpp"

namespace palace::stereo {
namespace {

// Taps over a row, kTaps at a time (each pixel's sums still taken tap by tap, in order): the
// neighbour rows n[t] against the centre row c, `width` pixels. Written for GCC's vectoriser; a
// pass per tap spent more on loading and storing the sums than on the taps.
template <int kTaps>
__attribute__((always_inline)) inline void AddTaps(const std::uint8_t* const* n,
                                                   const std::uint8_t* __restrict c, int width,
                                                   const float* space_weight,
                                                   const float* __restrict range_weight,
                                                   float* __restrict sum,
                                                   float* __restrict weight) {
  for (int x = 0; x < width; ++x) {
    const int centre = c[x];
    float s = sum[x], w_sum = weight[x];
    for (int t = 0; t < kTaps; ++t) {
      const int v = n[t][x];
      const float w = space_weight[t] * range_weight[std::abs(v - centre)];
      s += static_cast<float>(v) * w;
      w_sum += w;
    }
    sum[x] = s;
    weight[x] = w_sum;
  }
}

// Every tap of one output row into sum and weight (zeroed here).
PALACE_CLONES_AVX2 void FilterRow(const std::uint8_t* const* rows, const std::uint8_t* centre,
                                  int width, int taps, const float* space_weight,
                                  const float* range_weight, float* sum, float* weight) {
  std::fill_n(sum, width, 0.0f);
  std::fill_n(weight, width, 0.0f);
  int k = 0;
  for (; k + 4 <= taps; k += 4)
    AddTaps<4>(rows + k, centre, width, space_weight + k, range_weight, sum, weight);
  for (; k < taps; ++k)
    AddTaps<1>(rows + k, centre, width, space_weight + k, range_weight, sum, weight);
}

}  // namespace

BilateralFilter8u::BilateralFilter8u(double sigma_space_px, double sigma_range_dn)
    : m_sigma_space_px(sigma_space_px),
      m_sigma_range_dn(sigma_range_dn),
      m_radius(std::max(1, static_cast<int>(std::lrint(sigma_space_px * 1.5)))) {
  const double range_coeff = -0.5 / (sigma_range_dn * sigma_range_dn);
  const double space_coeff = -0.5 / (sigma_space_px * sigma_space_px);
  for (int i = 0; i < 256; ++i)
    m_range_weight[static_cast<std::size_t>(i)] =
        static_cast<float>(std::exp(static_cast<double>(i * i) * range_coeff));
  for (int dy = -m_radius; dy <= m_radius; ++dy)
    for (int dx = -m_radius; dx <= m_radius; ++dx) {
      const double r = std::sqrt(static_cast<double>(dx * dx + dy * dy));
      if (r > m_radius) continue;
      m_space_weight.push_back(static_cast<float>(std::exp(r * r * space_coeff)));
      m_tap_x.push_back(dx);
      m_tap_y.push_back(dy);
    }
}

void BilateralFilter8u::Apply(const cv::Mat& in, cv::Mat* out, int threads) {
  const int W = in.cols, H = in.rows, R = m_radius;
  m_padded.create(H + 2 * R, W + 2 * R, CV_8UC1);
  for (int y = 0; y < H + 2 * R; ++y) {  // BORDER_REPLICATE
    const std::uint8_t* s = in.ptr<std::uint8_t>(std::clamp(y - R, 0, H - 1));
    std::uint8_t* p = m_padded.ptr<std::uint8_t>(y);
    std::fill_n(p, R, s[0]);
    std::memcpy(p + R, s, static_cast<std::size_t>(W));
    std::fill_n(p + R + W, R, s[W - 1]);
  }
  out->create(H, W, CV_8UC1);
  const int bands = std::clamp(threads, 1, H);
  if (m_bands.size() < static_cast<std::size_t>(bands))
    m_bands.resize(static_cast<std::size_t>(bands));
  const auto taps = static_cast<int>(m_space_weight.size());
  for (Band& b : m_bands) {
    b.rows.resize(m_space_weight.size());  // no allocation once sized
    if (b.sum.size() < static_cast<std::size_t>(W)) {
      b.sum.resize(static_cast<std::size_t>(W));
      b.weight.resize(static_cast<std::size_t>(W));
    }
  }
  auto band = [&](int i) {
    Band& b = m_bands[static_cast<std::size_t>(i)];
    for (int y = H * i / bands; y < H * (i + 1) / bands; ++y) {
      for (int k = 0; k < taps; ++k) {
        const auto t = static_cast<std::size_t>(k);
        b.rows[t] = m_padded.ptr<std::uint8_t>(y + R + m_tap_y[t]) + R + m_tap_x[t];
      }
      FilterRow(b.rows.data(), m_padded.ptr<std::uint8_t>(y + R) + R, W, taps,
                m_space_weight.data(), m_range_weight.data(), b.sum.data(), b.weight.data());
      std::uint8_t* o = out->ptr<std::uint8_t>(y);
      for (int x = 0; x < W; ++x)  // the centre tap weighs 1, so the weight is never 0
        o[x] = static_cast<std::uint8_t>(std::nearbyint(b.sum[static_cast<std::size_t>(x)] /
                                                        b.weight[static_cast<std::size_t>(x)]));
    }
  };
  m_threads.Run(bands, band);
}

}  // namespace palace::stereo
