// Window sums of the plane-fit moments of an elevation grid's known cells, row by row.
//
// The hazard maps fit a plane to the known cells of a square window round every cell (slope
// over the lander's window, roughness over the 1 m one) and average a smaller window (Z̄).
// All they need of a window are sums of moments of its known cells: with x the column and y
// the row from the grid's centre and v the elevation from a reference,
//
//   moment  0  1  2  3  4   5   6   7   8
//           1  v  x  y  xx  xy  yy  xv  yv
//
// summed over the cells of the window that are known, cells beyond the grid counting as
// unknown. WindowMoments produces one row of those sums at a time for up to three windows at
// once, by separable running sums in doubles (whose rounding stays far below the floats the
// sums are read as, so nothing drifts over the grid): column sums updated by the row entering and
// the row leaving each window, then row sums by prefix differences (x is constant down a column, so
// five column sums give all nine). The moments are computed from the elevations as each row enters
// or leaves, never stored as images: the 20 OpenCV box filters of stored moment images that this
// replaces were half of the hazard maps' time.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace palace::slad::detail {

inline constexpr int kPlaneMoments = 9;

struct MomentWindow {
  int half = 1;                 // side 2·half + 1 cells
  int moments = kPlaneMoments;  // sums the first `moments` moments (2: count and Σv)
};

class WindowMoments {
 public:
  // z: CV_32FC1, square, NaN where unknown; z_ref: the reference elevation. Up to three
  // windows. Rows are then produced in order, 0 to N − 1, by Next().
  void Start(const cv::Mat& z, double z_ref, const MomentWindow* windows, int count);
  // Advances to the next row (the first call gives row 0); false past the last row.
  bool Next();
  int row() const { return m_row; }
  // Window w's sums of moment k along the current row, N floats.
  const float* Sums(int w, int k) const { return m_out[w].data() + k * m_n; }

 private:
  void Accumulate(int w, int source_row, double sign);
  template <int M>
  void RowSums(int w);

  static constexpr int kMaxWindows = 3;
  static constexpr int kColumnMoments = 5;  // 1, v, y, yy, yv down each column
  cv::Mat m_z;
  double m_z_ref = 0;
  int m_n = 0, m_row = -1, m_windows = 0;
  MomentWindow m_window[kMaxWindows];
  std::vector<double> m_column[kMaxWindows];  // kColumnMoments × N column sums
  std::vector<float> m_out[kMaxWindows];      // moments × N window sums of the current row
  std::vector<double> m_prefix;               // per moment: pad, N + 1 prefix sums, pad
  int m_pad = 0, m_prefix_stride = 0;
};

}  // namespace palace::slad::detail
