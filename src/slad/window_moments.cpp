#include "palace/slad/window_moments.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace palace::slad::detail {

void WindowMoments::Start(const cv::Mat& z, double z_ref, const MomentWindow* windows, int count) {
  m_z = z;
  m_z_ref = z_ref;
  m_n = z.rows;
  m_row = -1;
  m_windows = std::clamp(count, 0, kMaxWindows);
  for (int w = 0; w < m_windows; ++w) {
    m_window[w] = windows[w];
    m_window[w].half = std::clamp(m_window[w].half, 0, m_n);
    // Two moments (count and Σv) or all nine.
    m_window[w].moments = m_window[w].moments <= 2 ? 2 : kPlaneMoments;
    // Sized for every moment whatever the window sums, so a later Start() allocates nothing.
    m_column[w].assign(static_cast<std::size_t>(kColumnMoments) * m_n, 0.0);
    m_out[w].resize(static_cast<std::size_t>(kPlaneMoments) * m_n);
  }
  m_pad = 0;
  for (int w = 0; w < m_windows; ++w)
    m_pad = std::max(m_pad, m_window[w].half);
  m_prefix_stride = m_n + 1 + 2 * m_pad;
  // The pad follows the lander's window in cells, which changes from frame to frame with the
  // grid's extent: room for the widest (half ≤ N) at once, so no later frame allocates.
  m_prefix.reserve(static_cast<std::size_t>(3 * m_n + 1) * kPlaneMoments);
  m_prefix.resize(static_cast<std::size_t>(m_prefix_stride) * kPlaneMoments);
}

// Adds sign × one row's column moments to window w's column sums: 1, v, y, yy, yv of the known
// cells (x is constant down a column, so the x moments come from these in the row pass). The
// terms (a float less the reference, times a half-integer below 2^10) are exact in doubles at a
// scene's elevations, so a row that leaves takes away what it brought, to a rounding far below
// the floats' the sums are read as: nothing drifts down the grid.
void WindowMoments::Accumulate(int w, int source_row, double sign) {
  const int n = m_n;
  const float* zr = m_z.ptr<float>(source_row);
  const double y = source_row - 0.5 * (n - 1), z_ref = m_z_ref;
  double* col = m_column[w].data();
  double* __restrict c_m = col;
  double* __restrict c_v = col + n;
  if (m_window[w].moments <= 2) {
    for (int c = 0; c < n; ++c) {
      const float zc = zr[c];
      const bool known = std::abs(zc) <= FLT_MAX;  // false for NaN
      c_m[c] += known ? sign : 0.0;
      c_v[c] += known ? sign * (double{zc} - z_ref) : 0.0;
    }
    return;
  }
  double* __restrict c_my = col + 2 * n;
  double* __restrict c_myy = col + 3 * n;
  double* __restrict c_vy = col + 4 * n;
  const double sy = sign * y, syy = sign * y * y;
  for (int c = 0; c < n; ++c) {
    const float zc = zr[c];
    const bool known = std::abs(zc) <= FLT_MAX;
    const double v = known ? sign * (double{zc} - z_ref) : 0.0;
    c_m[c] += known ? sign : 0.0;
    c_v[c] += v;
    c_my[c] += known ? sy : 0.0;
    c_myy[c] += known ? syy : 0.0;
    c_vy[c] += v * y;
  }
}

// Row sums of window w's column sums, the window clipped to the grid: prefix sums along the
// row, all moments' chains interleaved (one chain at a time was bound by the adds' latency),
// each moment's prefix padded with its first and last values so that the differences need no
// clipping (with clipping they did not vectorise).
template <int M>
void WindowMoments::RowSums(int w) {
  const int n = m_n, h = m_window[w].half;
  const double* col = m_column[w].data();
  const double centre = 0.5 * (n - 1);
  double* prefix[M];
  for (int k = 0; k < M; ++k) {
    prefix[k] = m_prefix.data() + static_cast<std::ptrdiff_t>(k) * m_prefix_stride + m_pad;
    std::fill(prefix[k] - h, prefix[k] + 1, 0.0);
  }
  double p[M] = {};
  for (int c = 0; c < n; ++c) {
    const double x = c - centre, cm = col[c], cv = col[n + c];
    double f[M];
    f[0] = cm;
    f[1] = cv;
    if constexpr (M == kPlaneMoments) {
      const double cmy = col[2 * n + c];
      f[2] = x * cm;
      f[3] = cmy;
      f[4] = x * x * cm;
      f[5] = x * cmy;
      f[6] = col[3 * n + c];
      f[7] = x * cv;
      f[8] = col[4 * n + c];
    }
    for (int k = 0; k < M; ++k) {
      p[k] += f[k];
      prefix[k][c + 1] = p[k];
    }
  }
  for (int k = 0; k < M; ++k) {
    std::fill(prefix[k] + n + 1, prefix[k] + n + 1 + h, p[k]);
    const double* hi = prefix[k] + h + 1;
    const double* lo = prefix[k] - h;
    float* out = m_out[w].data() + static_cast<std::ptrdiff_t>(k) * n;
    for (int c = 0; c < n; ++c)
      out[c] = static_cast<float>(hi[c] - lo[c]);
  }
}

bool WindowMoments::Next() {
  if (m_row + 1 >= m_n) return false;
  ++m_row;
  const int n = m_n;
  for (int w = 0; w < m_windows; ++w) {
    const int h = m_window[w].half;
    if (m_row == 0) {
      for (int r = 0; r <= std::min(h, n - 1); ++r)
        Accumulate(w, r, 1.0);
    } else {
      if (m_row + h < n) Accumulate(w, m_row + h, 1.0);
      if (m_row - h - 1 >= 0) Accumulate(w, m_row - h - 1, -1.0);
    }
    if (m_window[w].moments <= 2)
      RowSums<2>(w);
    else
      RowSums<kPlaneMoments>(w);
  }
  return true;
}

}  // namespace palace::slad::detail
