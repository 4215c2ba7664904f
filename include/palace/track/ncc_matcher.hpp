// Zero-mean normalised cross-correlation of a template over a search window: the "convolution"
// of thesis §2.2 step 3 (Fig. 2.10), scored as OpenCV's TM_CCOEFF_NORMED,
//
//   score(p) = Σ_u T'(u) I'(p + u) / sqrt(Σ_u T'(u)² · Σ_u I'(p + u)²)
//
// with T' and I' the template and the image window less their means. Only the positions whose
// template lies inside both the search window and the image are scored, so a search side S and
// a template side T give an effective window of S − T + 1 positions a side (thesis Fig. 4.29).
// Pixels follow docs/conventions.md: (0, 0) is the centre of the top-left pixel.
//
// The template's zero-mean copy and norm are computed once (SetTemplate); each Match() converts
// the window to floats once, correlates 64 positions at a time with the sums kept in vector
// registers (AVX2 on x86-64 where the CPU has it, src/stereo/simd_targets.hpp), and normalises
// each score row with the window sums and sums of squares slid along the window (integers,
// exact). Buffers are kept: after Reserve() (or the first Match of the largest window) nothing
// is allocated.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace palace::track {

// The best score of a Match and where it is.
struct NccPeak {
  Eigen::Vector2i integer_px{0, 0};  // template centre at the best score, image px
  Eigen::Vector2d pixel{0, 0};       // the same refined to sub-pixel (quadratic fit, 3×3)
  double score = 0;                  // NCC at integer_px, [−1, 1]
  bool on_border = false;            // on the effective window's edge: not refined
};

class NccMatcher {
 public:
  // Sizes the buffers for templates up to template_side and windows up to max_search_side.
  void Reserve(int template_side, int max_search_side);

  // The template: side × side grey levels, row-major, side odd. A flat template (norm 0) scores
  // 0 everywhere.
  void SetTemplate(const float* pixels, int side);
  int template_side() const { return m_side; }
  // sqrt(Σ T'²), grey levels.
  double template_norm() const { return m_norm; }

  // Scores the template centred at every pixel of the search_side × search_side window centred
  // on centre_px (clipped to the image) and finds the best. grey: CV_8UC1. False when no
  // position fits (the window is off the image or smaller than the template).
  bool Match(const cv::Mat& grey, const Eigen::Vector2i& centre_px, int search_side, NccPeak* peak);

  // The last Match's scores: rows × cols, row stride score_stride(); score (r, c) is the
  // template centred at score_origin_px() + (c, r).
  const float* scores() const { return m_scores.data(); }
  int score_rows() const { return m_rows; }
  int score_cols() const { return m_cols; }
  int score_stride() const { return m_score_stride; }
  Eigen::Vector2i score_origin_px() const { return m_origin; }

 private:
  int m_side = 0;
  double m_norm = 0;
  std::vector<float> m_template;  // zero-mean
  std::vector<float> m_window;    // the window as floats, rows padded for the blocked loop
  std::vector<std::uint32_t> m_col_sum, m_col_sq;  // over the template's rows, per column
  std::vector<std::uint32_t> m_win_sum, m_win_sq;  // over the template, per position of a row
  std::vector<float> m_scores;
  int m_rows = 0, m_cols = 0, m_score_stride = 0;
  Eigen::Vector2i m_origin{0, 0};
};

// Sub-pixel offset of a peak from the 3×3 scores around it (row-major, centre s[4]): the
// maximum of the quadratic through the centre, its four neighbours and the diagonals' cross
// term; the separable parabolas where that quadratic is not a maximum. Each component in
// [−0.5, 0.5].
Eigen::Vector2d QuadraticPeakOffset(const float s[9]);

}  // namespace palace::track
