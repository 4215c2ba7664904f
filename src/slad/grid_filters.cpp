#include "palace/slad/grid_filters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace palace::slad::detail {

void DistanceToHazard(const cv::Mat& hazard, double cell_m, cv::Mat* distance_m,
                      DistanceScratch* s) {
  const int rows = hazard.rows, cols = hazard.cols;
  distance_m->create(rows, cols, CV_32FC1);
  s->column_sq.resize(static_cast<std::size_t>(rows) * cols);
  s->nearest.resize(cols);
  s->vertex.resize(static_cast<std::size_t>(cols) + 2);
  s->bound.resize(static_cast<std::size_t>(cols) + 3);
  // Along the columns: the distance to the nearest hazard above (the row above the grid is
  // one), then below (the row beneath is one), in whole rows, so the squares are exact.
  std::fill(s->nearest.begin(), s->nearest.end(), -1);
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* h = hazard.ptr<std::uint8_t>(r);
    float* sq = s->column_sq.data() + static_cast<std::ptrdiff_t>(r) * cols;
    int* last = s->nearest.data();
    for (int c = 0; c < cols; ++c) {
      if (h[c]) last[c] = r;
      sq[c] = static_cast<float>(r - last[c]);
    }
  }
  std::fill(s->nearest.begin(), s->nearest.end(), rows);
  for (int r = rows - 1; r >= 0; --r) {
    const std::uint8_t* h = hazard.ptr<std::uint8_t>(r);
    float* sq = s->column_sq.data() + static_cast<std::ptrdiff_t>(r) * cols;
    int* next = s->nearest.data();
    for (int c = 0; c < cols; ++c) {
      if (h[c]) next[c] = r;
      const float d = std::min(sq[c], static_cast<float>(next[c] - r));
      sq[c] = d * d;
    }
  }
  // Along the rows: d²(c) = min over q of (c − q)² + f(q), q from −1 (the column left of the
  // grid, all hazard: f = 0) to cols (likewise), the lower envelope of those parabolas. In
  // positions p = q + 1 over a row of f with its two border zeros, and with 1 / (2 (q − p)) from
  // a table: a division per parabola was a third of the transform's time.
  const int n = cols + 2;
  s->row.resize(n);
  s->half_inverse.resize(n);
  for (int d = 1; d < n; ++d)
    s->half_inverse[d] = 0.5 / d;
  const double inf = std::numeric_limits<double>::infinity();
  int* v = s->vertex.data();
  double* z = s->bound.data();
  double* f = s->row.data();
  const double* half_inverse = s->half_inverse.data();
  for (int r = 0; r < rows; ++r) {
    const float* sq = s->column_sq.data() + static_cast<std::ptrdiff_t>(r) * cols;
    f[0] = f[n - 1] = 0;
    for (int c = 0; c < cols; ++c)
      f[c + 1] = sq[c];
    int k = 0;
    v[0] = 0;
    z[0] = -inf;
    z[1] = inf;
    for (int q = 1; q < n; ++q) {
      const double fq = f[q] + static_cast<double>(q) * q;
      double meet;
      while (true) {
        const int p = v[k];
        meet = (fq - (f[p] + static_cast<double>(p) * p)) * half_inverse[q - p];
        if (meet > z[k] || k == 0) break;
        --k;
      }
      ++k;
      v[k] = q;
      z[k] = meet;
      z[k + 1] = inf;
    }
    float* out = distance_m->ptr<float>(r);
    k = 0;
    for (int q = 1; q <= cols; ++q) {
      while (z[k + 1] < q)
        ++k;
      const double d2 = static_cast<double>(q - v[k]) * (q - v[k]) + f[v[k]];
      out[q - 1] = static_cast<float>(std::sqrt(d2) * cell_m);
    }
  }
}

void DilateSquare(const cv::Mat& src, int half, cv::Mat* dst, cv::Mat* row_any,
                  std::vector<int>* counts) {
  const int rows = src.rows, cols = src.cols;
  dst->create(rows, cols, CV_8UC1);
  row_any->create(rows, cols, CV_8UC1);
  // Along each row: any within ±half, by a running count.
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* in = src.ptr<std::uint8_t>(r);
    std::uint8_t* out = row_any->ptr<std::uint8_t>(r);
    int n = 0;
    for (int c = 0; c < std::min(half, cols); ++c)
      n += in[c] ? 1 : 0;
    for (int c = 0; c < cols; ++c) {
      if (c + half < cols) n += in[c + half] ? 1 : 0;
      if (c - half - 1 >= 0) n -= in[c - half - 1] ? 1 : 0;
      out[c] = n > 0 ? 1 : 0;
    }
  }
  // Down each column: any of those within ±half rows.
  counts->assign(cols, 0);
  int* n = counts->data();
  auto add = [&](int r, int sign) {
    const std::uint8_t* a = row_any->ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c)
      n[c] += sign * a[c];
  };
  for (int r = 0; r < std::min(half, rows); ++r)
    add(r, 1);
  for (int r = 0; r < rows; ++r) {
    if (r + half < rows) add(r + half, 1);
    if (r - half - 1 >= 0) add(r - half - 1, -1);
    std::uint8_t* out = dst->ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c)
      out[c] = n[c] > 0 ? 1 : 0;
  }
}

void Mean3x3(const cv::Mat& src, cv::Mat* dst) {
  const int rows = src.rows, cols = src.cols;
  dst->create(rows, cols, CV_32FC1);
  for (int r = 0; r < rows; ++r) {
    const float* up = src.ptr<float>(std::max(r - 1, 0));
    const float* mid = src.ptr<float>(r);
    const float* down = src.ptr<float>(std::min(r + 1, rows - 1));
    float* out = dst->ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const int l = std::max(c - 1, 0), rt = std::min(c + 1, cols - 1);
      const float sum =
          (up[l] + up[c] + up[rt]) + (mid[l] + mid[c] + mid[rt]) + (down[l] + down[c] + down[rt]);
      out[c] = sum * (1.0f / 9.0f);
    }
  }
}

}  // namespace palace::slad::detail
