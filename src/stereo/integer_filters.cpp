#include "palace/stereo/integer_filters.hpp"

#include <algorithm>
#include <cmath>

#include "simd_targets.hpp"

namespace palace::stereo {
namespace {

// OpenCV's taps for an 8-bit Gaussian (smooth.dispatch.cpp: getGaussianKernelBitExact, then
// getGaussianKernelFixedPoint_ED with 8 fraction bits).
std::vector<std::int32_t> QuantisedGaussian(double sigma_px) {
  const int n = static_cast<int>(std::lrint(sigma_px * 6 + 1)) | 1;
  const int half = n / 2;
  const double scale = -0.125 / (sigma_px * sigma_px);  // x runs over even numbers: 2·offset
  std::vector<double> tails(static_cast<std::size_t>(half));
  double sum = 0;
  for (int i = 0, x = 1 - n; i < half; ++i, x += 2) {
    tails[static_cast<std::size_t>(i)] = std::exp(static_cast<double>(x * x) * scale);
    sum += tails[static_cast<std::size_t>(i)];
  }
  const double normaliser = 1 / (2 * sum + 1);
  std::vector<std::int32_t> taps(static_cast<std::size_t>(n));
  double error = 0;
  std::int32_t total = 0;
  for (int i = 0; i < half; ++i) {
    const double wanted = tails[static_cast<std::size_t>(i)] * normaliser * 256 + error;
    const auto tap = static_cast<std::int32_t>(std::nearbyint(wanted));
    error = wanted - tap;
    taps[static_cast<std::size_t>(i)] = taps[static_cast<std::size_t>(n - 1 - i)] = tap;
    total += 2 * tap;
  }
  taps[static_cast<std::size_t>(half)] = 256 - total;
  return taps;
}

int Reflect101(int p, int n) {
  if (n == 1) return 0;
  while (p < 0 || p >= n)
    p = p < 0 ? -p : 2 * n - 2 - p;
  return p;
}

// One output row: the column pass in 16 bits (Σ kᵢ·v ≤ 255·256, exact), the row edges
// replicated into the padding, then the row pass in 32 bits. Built for AVX2 and the baseline,
// the CPU's picked at load time: the loops are the whole cost and vectorise in both.
PALACE_CLONES_AVX2 void GaussianRow(const std::uint8_t* const* rows, const std::int32_t* taps,
                                    int n, int W, std::uint16_t* column, std::uint32_t* sums,
                                    std::uint8_t* out) {
  const int r = n / 2;
  std::uint16_t* c = column + r;
  for (int x = 0; x < W; ++x)
    c[x] = static_cast<std::uint16_t>(taps[r] * rows[r][x]);
  for (int j = 0; j < r; ++j) {
    const std::uint8_t* a = rows[j];
    const std::uint8_t* b = rows[n - 1 - j];
    const auto k = static_cast<std::uint16_t>(taps[j]);  // a tail tap < 128: no overflow
    for (int x = 0; x < W; ++x)
      c[x] = static_cast<std::uint16_t>(c[x] + k * (a[x] + b[x]));
  }
  for (int j = 0; j < r; ++j) {
    column[j] = c[0];
    c[W + j] = c[W - 1];
  }
  for (int x = 0; x < W; ++x)
    sums[x] = static_cast<std::uint32_t>(taps[r]) * c[x];
  for (int j = 0; j < r; ++j) {
    const std::uint16_t* a = column + j;
    const std::uint16_t* b = column + n - 1 - j;
    const auto k = static_cast<std::uint32_t>(taps[j]);
    for (int x = 0; x < W; ++x)
      sums[x] += k * (std::uint32_t{a[x]} + b[x]);
  }
  for (int x = 0; x < W; ++x)  // Σ ≤ 255·2¹⁶: never saturates
    out[x] = static_cast<std::uint8_t>((sums[x] + (1u << 15)) >> 16);
}

}  // namespace

GaussianBlur8u::GaussianBlur8u(double sigma_px)
    : m_sigma_px(sigma_px), m_taps(QuantisedGaussian(sigma_px)) {}

void GaussianBlur8u::Apply(const cv::Mat& in, cv::Mat* out) {
  const int H = in.rows, W = in.cols;
  const int n = static_cast<int>(m_taps.size()), r = n / 2;
  m_column.resize(static_cast<std::size_t>(W + 2 * r));
  m_sums.resize(static_cast<std::size_t>(W));
  m_row_pointers.resize(static_cast<std::size_t>(n));
  out->create(H, W, CV_8UC1);
  for (int y = 0; y < H; ++y) {
    for (int j = 0; j < n; ++j)
      m_row_pointers[static_cast<std::size_t>(j)] =
          in.ptr<std::uint8_t>(std::clamp(y + j - r, 0, H - 1));
    GaussianRow(m_row_pointers.data(), m_taps.data(), n, W, m_column.data(), m_sums.data(),
                out->ptr<std::uint8_t>(y));
  }
}

namespace {

// One output row of PyrDown8u, all in 16 bits (Σ ≤ 255·256): the column pass over the five
// source rows at full width, its ends reflected into the padding, then the row pass at every
// second column.
PALACE_CLONES_AVX2 void PyrDownRow(const std::uint8_t* const* rows, int W, std::uint16_t* column,
                                   std::uint8_t* out) {
  std::uint16_t* c = column + 2;
  for (int x = 0; x < W; ++x)
    c[x] = static_cast<std::uint16_t>(rows[0][x] + 4 * (rows[1][x] + rows[3][x]) + 6 * rows[2][x] +
                                      rows[4][x]);
  for (const int x : {-2, -1, W, W + 1})
    c[x] = c[Reflect101(x, W)];
  const int W2 = (W + 1) / 2;
  for (int x = 0; x < W2; ++x) {
    const std::uint16_t* p = c + 2 * x;
    out[x] = static_cast<std::uint8_t>((p[-2] + 4 * (p[-1] + p[1]) + 6 * p[0] + p[2] + 128) >> 8);
  }
}

}  // namespace

void PyrDown8u(const cv::Mat& in, cv::Mat* out, std::vector<std::uint16_t>* column) {
  const int H = in.rows, W = in.cols;
  column->resize(static_cast<std::size_t>(W + 4));
  out->create((H + 1) / 2, (W + 1) / 2, CV_8UC1);
  for (int y = 0; y < out->rows; ++y) {
    const std::uint8_t* rows[5];
    for (int j = 0; j < 5; ++j)
      rows[j] = in.ptr<std::uint8_t>(Reflect101(2 * y + j - 2, H));
    PyrDownRow(rows, W, column->data(), out->ptr<std::uint8_t>(y));
  }
}

}  // namespace palace::stereo
