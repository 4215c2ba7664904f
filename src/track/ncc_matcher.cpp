#include "palace/track/ncc_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "../stereo/simd_targets.hpp"

// The vector helpers are always inlined, so no vector crosses a call and the ABI note about
// 32-byte vectors without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#define PALACE_INLINE inline __attribute__((always_inline))

namespace palace::track {

namespace {

// Eight floats: GCC's and Clang's generic vectors (one AVX register in the AVX2 build, two SSE
// or NEON registers elsewhere; no intrinsics, so no CPU guards).
typedef float NccFloat8 __attribute__((vector_size(32)));
constexpr int kNccLanes = 8;
// Vectors of positions scored together: their sums stay in registers over the whole template
// (eight accumulators, the broadcast tap and a load fit AVX2's sixteen registers).
constexpr int kNccVectors = 8;
constexpr int kNccBlock = kNccLanes * kNccVectors;

std::size_t Sz(long long n) {
  return static_cast<std::size_t>(std::max(0LL, n));
}

PALACE_INLINE NccFloat8 LoadFloat8(const float* p) {
  NccFloat8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The correlations Σ T'(u) I(x + u) of every position: rows × blocks·kNccBlock, each block of
// kNccBlock consecutive positions of a score row accumulated in registers over the template's
// rows against the window's (the scores' loads and stores per template pixel were the time of
// the plain loop). Built for AVX2 beside the baseline on x86-64 (simd_targets.hpp).
PALACE_CLONES_AVX2 void Correlate(const float* __restrict window, int window_stride,
                                  const float* __restrict tmpl, int side, int rows, int blocks,
                                  float* __restrict out, int out_stride) {
  for (int r = 0; r < rows; ++r) {
    for (int b = 0; b < blocks; ++b) {
      const float* wb = window + static_cast<std::ptrdiff_t>(r) * window_stride + b * kNccBlock;
      NccFloat8 acc[kNccVectors] = {};
      for (int ty = 0; ty < side; ++ty) {
        const float* w = wb + static_cast<std::ptrdiff_t>(ty) * window_stride;
        const float* t = tmpl + static_cast<std::ptrdiff_t>(ty) * side;
        for (int tx = 0; tx < side; ++tx) {
          const float tv = t[tx];
#pragma GCC unroll 8
          for (int k = 0; k < kNccVectors; ++k)
            acc[k] += tv * LoadFloat8(w + tx + k * kNccLanes);
        }
      }
      float* o = out + static_cast<std::ptrdiff_t>(r) * out_stride + b * kNccBlock;
      std::memcpy(o, acc, sizeof acc);
    }
  }
}

double ParabolaOffset(double minus, double centre, double plus) {
  const double curvature = minus - 2 * centre + plus;
  if (!(curvature < 0)) return 0;
  return std::clamp(0.5 * (minus - plus) / curvature, -0.5, 0.5);
}

}  // namespace

void NccMatcher::Reserve(int template_side, int max_search_side) {
  const long long s = max_search_side, t = template_side;
  m_template.reserve(Sz(t * t));
  const long long stride = s + kNccBlock;
  m_window.reserve(Sz(stride * (s + 1)));
  m_sum.reserve(Sz((s + 1) * (s + 1)));
  m_sum_sq.reserve(Sz((s + 1) * (s + 1)));
  m_scores.reserve(Sz((s - t + 1 + kNccBlock) * (s - t + 1)));
}

void NccMatcher::SetTemplate(const float* pixels, int side) {
  m_side = side;
  const std::size_t n = Sz(static_cast<long long>(side) * side);
  m_template.assign(pixels, pixels + n);
  double mean = 0;
  for (float v : m_template)
    mean += double{v};
  mean /= static_cast<double>(n);
  double sq = 0;
  for (float& v : m_template) {
    v = static_cast<float>(double{v} - mean);
    sq += double{v} * double{v};
  }
  m_norm = std::sqrt(sq);
}

bool NccMatcher::Match(const cv::Mat& grey, const Eigen::Vector2i& centre_px, int search_side,
                       NccPeak* peak) {
  const int half = search_side / 2, t = m_side;
  const int x0 = std::max(0, centre_px.x() - half), y0 = std::max(0, centre_px.y() - half);
  const int x1 = std::min(grey.cols, centre_px.x() + half + 1);
  const int y1 = std::min(grey.rows, centre_px.y() + half + 1);
  const int w = x1 - x0, h = y1 - y0;
  m_rows = m_cols = 0;
  if (t <= 0 || w < t || h < t) return false;
  m_rows = h - t + 1;
  m_cols = w - t + 1;
  const int blocks = (m_cols + kNccBlock - 1) / kNccBlock;
  m_score_stride = blocks * kNccBlock;
  m_origin = Eigen::Vector2i(x0 + t / 2, y0 + t / 2);

  // The window as floats, each row padded so that the last block reads zeros; its integral
  // images (exact in integers: 161² pixels of 255² stay below 2^31 for the sums of squares).
  const int stride = m_score_stride + t - 1;
  m_window.resize(Sz(static_cast<long long>(stride) * h));
  m_sum.resize(Sz(static_cast<long long>(w + 1) * (h + 1)));
  m_sum_sq.resize(m_sum.size());
  std::fill(m_sum.begin(), m_sum.begin() + w + 1, 0);
  std::fill(m_sum_sq.begin(), m_sum_sq.begin() + w + 1, 0LL);
  for (int r = 0; r < h; ++r) {
    const uchar* src = grey.ptr<uchar>(y0 + r) + x0;
    float* dst = m_window.data() + static_cast<std::ptrdiff_t>(r) * stride;
    int* s_prev = m_sum.data() + static_cast<std::ptrdiff_t>(r) * (w + 1);
    int* s_row = s_prev + (w + 1);
    long long* q_prev = m_sum_sq.data() + static_cast<std::ptrdiff_t>(r) * (w + 1);
    long long* q_row = q_prev + (w + 1);
    int run = 0;
    long long run_sq = 0;
    s_row[0] = 0;
    q_row[0] = 0;
    for (int c = 0; c < w; ++c) {
      const int v = src[c];
      dst[c] = static_cast<float>(v);
      run += v;
      run_sq += v * v;
      s_row[c + 1] = s_prev[c + 1] + run;
      q_row[c + 1] = q_prev[c + 1] + run_sq;
    }
    std::fill(dst + w, dst + stride, 0.0f);
  }

  m_scores.resize(Sz(static_cast<long long>(m_score_stride) * m_rows));
  const double n = static_cast<double>(t) * t;
  const double tnorm = m_norm;
  Correlate(m_window.data(), stride, m_template.data(), t, m_rows, blocks, m_scores.data(),
            m_score_stride);
  int best_r = 0, best_c = 0;
  float best = -2;
  for (int r = 0; r < m_rows; ++r) {
    float* out = m_scores.data() + static_cast<std::ptrdiff_t>(r) * m_score_stride;
    // Normalise: the template is zero-mean, so Σ T' I = Σ T' I' and only the window's
    // variance is needed.
    const int* sa = m_sum.data() + static_cast<std::ptrdiff_t>(r) * (w + 1);
    const int* sb = sa + static_cast<std::ptrdiff_t>(t) * (w + 1);
    const long long* qa = m_sum_sq.data() + static_cast<std::ptrdiff_t>(r) * (w + 1);
    const long long* qb = qa + static_cast<std::ptrdiff_t>(t) * (w + 1);
    for (int c = 0; c < m_cols; ++c) {
      const double s = sb[c + t] - sb[c] - sa[c + t] + sa[c];
      const double q = static_cast<double>(qb[c + t] - qb[c] - qa[c + t] + qa[c]);
      const double var_n = q - s * s / n;
      const double denom = tnorm * std::sqrt(std::max(var_n, 0.0));
      const float score = denom > 1e-6 * n ? static_cast<float>(double{out[c]} / denom) : 0.0f;
      out[c] = score;
      if (score > best) {
        best = score;
        best_r = r;
        best_c = c;
      }
    }
  }

  peak->score = best;
  peak->integer_px = m_origin + Eigen::Vector2i(best_c, best_r);
  peak->pixel = peak->integer_px.cast<double>();
  peak->on_border = best_r == 0 || best_c == 0 || best_r == m_rows - 1 || best_c == m_cols - 1;
  if (!peak->on_border) {
    float s[9];
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc)
        s[(dr + 1) * 3 + dc + 1] =
            m_scores[Sz(static_cast<long long>(best_r + dr) * m_score_stride + best_c + dc)];
    peak->pixel += QuadraticPeakOffset(s);
  }
  return true;
}

Eigen::Vector2d QuadraticPeakOffset(const float s[9]) {
  // f ≈ f0 + g·d + ½ dᵀ H d from central differences; the step −H⁻¹g where H is negative
  // definite and the step stays within the pixel.
  double v[9];
  for (int i = 0; i < 9; ++i)
    v[i] = s[i];
  const double f0 = v[4];
  const double gx = 0.5 * (v[5] - v[3]), gy = 0.5 * (v[7] - v[1]);
  const double hxx = v[5] - 2 * f0 + v[3], hyy = v[7] - 2 * f0 + v[1];
  const double hxy = 0.25 * (v[8] - v[6] - v[2] + v[0]);
  const double det = hxx * hyy - hxy * hxy;
  if (hxx < 0 && det > 0) {
    const double dx = -(hyy * gx - hxy * gy) / det, dy = -(hxx * gy - hxy * gx) / det;
    if (std::abs(dx) <= 0.5 && std::abs(dy) <= 0.5) return {dx, dy};
  }
  return {ParabolaOffset(v[3], f0, v[5]), ParabolaOffset(v[1], f0, v[7])};
}

}  // namespace palace::track
