#include "palace/track/ncc_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

// Slides the column sums and sums of squares over the template's rows down one window row:
// `enter` comes in, `leave` goes out (unsigned, so wrapping is defined; the true values stay
// below 2^32).
PALACE_CLONES_AVX2 void SlideColumns(const uchar* __restrict enter, const uchar* __restrict leave,
                                     int w, std::uint32_t* __restrict sum,
                                     std::uint32_t* __restrict sq) {
  for (int c = 0; c < w; ++c) {
    const std::uint32_t a = enter[c], b = leave[c];
    sum[c] += a - b;
    sq[c] += a * a - b * b;
  }
}

// One score row: the window sums along the row from the column sums, then
// score = Σ T'I / (|T'| sqrt(Σ I² − (Σ I)² / n)), 0 where the window is flat. The sums of
// squares of a 255 px template's window reach 255⁴ < 2^32: unsigned, converted through int32.
PALACE_CLONES_AVX2 void NormaliseRow(const std::uint32_t* __restrict col_sum,
                                     const std::uint32_t* __restrict col_sq, int t, int cols,
                                     double tnorm, std::uint32_t* __restrict win_sum,
                                     std::uint32_t* __restrict win_sq, float* __restrict out) {
  std::uint32_t s = 0, q = 0;
  for (int c = 0; c < t; ++c) {
    s += col_sum[c];
    q += col_sq[c];
  }
  win_sum[0] = s;
  win_sq[0] = q;
  for (int c = 1; c < cols; ++c) {
    s += col_sum[c + t - 1] - col_sum[c - 1];
    q += col_sq[c + t - 1] - col_sq[c - 1];
    win_sum[c] = s;
    win_sq[c] = q;
  }
  const double n = static_cast<double>(t) * t, flat = 1e-6 * n;
  for (int c = 0; c < cols; ++c) {
    const double sd = static_cast<double>(static_cast<std::int32_t>(win_sum[c]));
    const double qd =
        static_cast<double>(static_cast<std::int32_t>(win_sq[c] ^ 0x80000000u)) + 2147483648.0;
    const double var_n = qd - sd * sd / n;
    const double denom = tnorm * std::sqrt(var_n > 0 ? var_n : 0.0);
    // Flat windows score 0: divided by 1 and multiplied by 0 rather than branched over, so that
    // the loop vectorises (GCC does not if-convert a division it would have to speculate; the
    // selects as named values, not inside the expression, which GCC 12 lowers to branches).
    const bool textured = denom > flat;
    const double divisor = textured ? denom : 1.0;
    const double keep = textured ? 1.0 : 0.0;
    const double score = double{out[c]} / divisor * keep;
    out[c] = static_cast<float>(score + 0.0);  // + 0: no −0 where flat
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
  m_col_sum.reserve(Sz(s));
  m_col_sq.reserve(Sz(s));
  m_win_sum.reserve(Sz(s - t + 1));
  m_win_sq.reserve(Sz(s - t + 1));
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

  // The window as floats, each row padded so that the last block reads zeros.
  const int stride = m_score_stride + t - 1;
  m_window.resize(Sz(static_cast<long long>(stride) * h));
  for (int r = 0; r < h; ++r) {
    const uchar* src = grey.ptr<uchar>(y0 + r) + x0;
    float* dst = m_window.data() + static_cast<std::ptrdiff_t>(r) * stride;
    for (int c = 0; c < w; ++c)
      dst[c] = static_cast<float>(src[c]);
    std::fill(dst + w, dst + stride, 0.0f);
  }

  m_scores.resize(Sz(static_cast<long long>(m_score_stride) * m_rows));
  Correlate(m_window.data(), stride, m_template.data(), t, m_rows, blocks, m_scores.data(),
            m_score_stride);

  // Normalise row by row with the window sums and sums of squares at each position, slid
  // down the window's columns and then along the row (integers, exact).
  m_col_sum.assign(Sz(w), 0);
  m_col_sq.assign(Sz(w), 0);
  for (int r = 0; r < t; ++r) {
    const uchar* src = grey.ptr<uchar>(y0 + r) + x0;
    for (int c = 0; c < w; ++c) {
      m_col_sum[Sz(c)] += src[c];
      m_col_sq[Sz(c)] += std::uint32_t{src[c]} * src[c];
    }
  }
  m_win_sum.resize(Sz(m_cols));
  m_win_sq.resize(Sz(m_cols));
  int best_r = 0, best_c = 0;
  float best = -2;
  for (int r = 0; r < m_rows; ++r) {
    if (r > 0)
      SlideColumns(grey.ptr<uchar>(y0 + r + t - 1) + x0, grey.ptr<uchar>(y0 + r - 1) + x0, w,
                   m_col_sum.data(), m_col_sq.data());
    float* out = m_scores.data() + static_cast<std::ptrdiff_t>(r) * m_score_stride;
    NormaliseRow(m_col_sum.data(), m_col_sq.data(), t, m_cols, m_norm, m_win_sum.data(),
                 m_win_sq.data(), out);
    for (int c = 0; c < m_cols; ++c) {
      if (out[c] > best) {
        best = out[c];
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
