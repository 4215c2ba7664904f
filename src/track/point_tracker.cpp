#include "palace/track/point_tracker.hpp"

#include <Eigen/LU>  // Matrix2d::inverse(): Clang emits no copy of it elsewhere to link to
#include <algorithm>
#include <cmath>

namespace palace::track {

namespace {

// Bilinear grey level of an 8-bit image at (x, y), clamped inside.
inline float BilinearAt(const cv::Mat& grey, double x, double y) {
  x = std::clamp(x, 0.0, grey.cols - 1.000001);
  y = std::clamp(y, 0.0, grey.rows - 1.000001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const uchar* a = grey.ptr<uchar>(y0) + x0;
  const uchar* b = grey.ptr<uchar>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * a[0] + fx * a[1]) + fy * ((1 - fx) * b[0] + fx * b[1]);
}

}  // namespace

const char* ToString(TemplatePolicy policy) {
  switch (policy) {
    case TemplatePolicy::kReplace:
      return "replace";
    case TemplatePolicy::kFirst:
      return "first";
    case TemplatePolicy::kHybrid:
      return "hybrid";
  }
  return "?";
}

void PointTracker::Reserve(int template_side, int max_search_side) {
  m_side = template_side;
  m_patch_side = 2 * template_side + 1;
  m_patch.assign(static_cast<std::size_t>(m_patch_side) * m_patch_side, 0.0f);
  m_template.assign(static_cast<std::size_t>(m_side) * m_side, 0.0f);
  const std::size_t inner = static_cast<std::size_t>(m_side - 2) * (m_side - 2);
  m_grad_x.assign(inner, 0.0f);
  m_grad_y.assign(inner, 0.0f);
  m_sample.assign(inner, 0.0f);
  m_matcher.Reserve(template_side, max_search_side);
}

void PointTracker::Anchor(const cv::Mat& grey, const Eigen::Vector2d& point_px,
                          bool round_to_pixel) {
  const int qx = static_cast<int>(std::lround(point_px.x()));
  const int qy = static_cast<int>(std::lround(point_px.y()));
  m_offset = round_to_pixel ? Eigen::Vector2d::Zero()
                            : Eigen::Vector2d(point_px.x() - qx, point_px.y() - qy);
  const int h = m_patch_side / 2;
  // Pixels beyond the image repeat its edge (a patch near the border still anchors).
  for (int r = 0; r < m_patch_side; ++r) {
    const int y = std::clamp(qy - h + r, 0, grey.rows - 1);
    const uchar* row = grey.ptr<uchar>(y);
    float* dst = m_patch.data() + static_cast<std::ptrdiff_t>(r) * m_patch_side;
    for (int c = 0; c < m_patch_side; ++c)
      dst[c] = row[std::clamp(qx - h + c, 0, grey.cols - 1)];
  }
  m_A.setIdentity();
}

double PointTracker::ScaleSinceReference() const {
  return std::sqrt(std::abs(m_A.determinant()));
}

void PointTracker::BuildTemplate() {
  const int h = m_side / 2, ph = m_patch_side / 2;
  if ((m_A - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-9) {
    for (int r = 0; r < m_side; ++r)
      std::copy_n(m_patch.data() + static_cast<std::ptrdiff_t>(r + ph - h) * m_patch_side + ph - h,
                  m_side, m_template.data() + static_cast<std::ptrdiff_t>(r) * m_side);
    return;
  }
  // Template pixel u (an offset in the current image) shows patch point A⁻¹u.
  const Eigen::Matrix2d A_inv = m_A.inverse();
  const double limit = m_patch_side - 1.000001;
  for (int r = 0; r < m_side; ++r) {
    for (int c = 0; c < m_side; ++c) {
      const Eigen::Vector2d p = A_inv * Eigen::Vector2d(c - h, r - h);
      const double x = std::clamp(p.x() + ph, 0.0, limit), y = std::clamp(p.y() + ph, 0.0, limit);
      const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
      const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
      const float* a = m_patch.data() + static_cast<std::ptrdiff_t>(y0) * m_patch_side + x0;
      const float* b = a + m_patch_side;
      m_template[static_cast<std::size_t>(r) * m_side + c] =
          (1 - fy) * ((1 - fx) * a[0] + fx * a[1]) + fy * ((1 - fx) * b[0] + fx * b[1]);
    }
  }
}

// The warped template's interior gradients (kept for the refinement) and their structure
// tensor G = Σ ∇T ∇Tᵀ, (grey levels)² summed over the (side − 2)² interior.
void PointTracker::TemplateGradients() {
  const int n = m_side, inner = n - 2;
  const std::size_t m = static_cast<std::size_t>(inner) * inner;
  double gxx = 0, gxy = 0, gyy = 0, t_mean = 0, t_sq = 0;
  for (int r = 1; r < n - 1; ++r) {
    for (int c = 1; c < n - 1; ++c) {
      const float* p = m_template.data() + static_cast<std::ptrdiff_t>(r) * n + c;
      const std::size_t i = static_cast<std::size_t>(r - 1) * inner + (c - 1);
      m_grad_x[i] = 0.5f * (p[1] - p[-1]);
      m_grad_y[i] = 0.5f * (p[n] - p[-n]);
      gxx += double{m_grad_x[i]} * double{m_grad_x[i]};
      gxy += double{m_grad_x[i]} * double{m_grad_y[i]};
      gyy += double{m_grad_y[i]} * double{m_grad_y[i]};
      t_mean += double{*p};
      t_sq += double{*p} * double{*p};
    }
  }
  m_structure << gxx, gxy, gxy, gyy;
  m_t_mean = t_mean / static_cast<double>(m);
  m_t_sd = std::sqrt(std::max(t_sq / static_cast<double>(m) - m_t_mean * m_t_mean, 0.0));
}

// The NCC peak's quadratic fit is biased by up to ≈ 0.2 px on real texture (the correlation
// peak is not a paraboloid). A few Gauss–Newton steps of gain- and bias-normalised Lucas–Kanade
// on the template's interior (its gradients fixed: the inverse formulation) bring that to a few
// hundredths; they start from the fit and must stay within a pixel of the integer peak.
void PointTracker::RefineTranslation(const cv::Mat& grey, NccPeak* peak) {
  const int n = m_side, h = n / 2, inner = n - 2;
  const std::size_t m = static_cast<std::size_t>(inner) * inner;
  const double gxx = m_structure(0, 0), gxy = m_structure(0, 1), gyy = m_structure(1, 1);
  const double t_mean = m_t_mean, t_sd = m_t_sd;
  const double det = gxx * gyy - gxy * gxy;
  if (!(det > 1e-9 * (gxx + gyy) * (gxx + gyy)) || !(t_sd > 0)) return;
  Eigen::Vector2d c = peak->pixel;
  for (int iteration = 0; iteration < 5; ++iteration) {
    double p_mean = 0, p_sq = 0;
    for (int r = 1; r < n - 1; ++r)
      for (int cc = 1; cc < n - 1; ++cc) {
        const float v = BilinearAt(grey, c.x() + (cc - h), c.y() + (r - h));
        m_sample[static_cast<std::size_t>(r - 1) * inner + (cc - 1)] = v;
        p_mean += double{v};
        p_sq += double{v} * double{v};
      }
    p_mean /= static_cast<double>(m);
    const double p_sd = std::sqrt(std::max(p_sq / static_cast<double>(m) - p_mean * p_mean, 0.0));
    if (!(p_sd > 0)) return;
    const double gain = t_sd / p_sd;
    double bx = 0, by = 0;
    for (int r = 1; r < n - 1; ++r)
      for (int cc = 1; cc < n - 1; ++cc) {
        const std::size_t i = static_cast<std::size_t>(r - 1) * inner + (cc - 1);
        const double e = (double{m_sample[i]} - p_mean) * gain -
                         (double{m_template[static_cast<std::size_t>(r) * n + cc]} - t_mean);
        bx += double{m_grad_x[i]} * e;
        by += double{m_grad_y[i]} * e;
      }
    const Eigen::Vector2d step((gyy * bx - gxy * by) / det, (gxx * by - gxy * bx) / det);
    c -= step;
    if ((c - peak->integer_px.cast<double>()).cwiseAbs().maxCoeff() > 1) return;  // diverged
    if (step.norm() < 0.005) break;
  }
  peak->pixel = c;
}

bool PointTracker::Match(const cv::Mat& grey, const Eigen::Vector2d& predicted_px, int search_side,
                         NccPeak* peak) {
  BuildTemplate();
  TemplateGradients();
  m_matcher.SetTemplate(m_template.data(), m_side);
  // The template centre is where the point's prediction less its warped offset lies.
  const Eigen::Vector2d warped_offset = m_A * m_offset;
  const Eigen::Vector2d centre = predicted_px - warped_offset;
  const Eigen::Vector2i c(static_cast<int>(std::lround(centre.x())),
                          static_cast<int>(std::lround(centre.y())));
  if (!m_matcher.Match(grey, c, search_side, peak)) return false;
  if (!peak->on_border) RefineTranslation(grey, peak);
  peak->pixel += warped_offset;
  return true;
}

void PointTracker::Accept(const cv::Mat& grey, const NccPeak& peak, TemplatePolicy policy,
                          double refresh_coherence, double refresh_scale_ratio) {
  m_refreshed = false;
  switch (policy) {
    case TemplatePolicy::kReplace:
      Anchor(grey, peak.pixel, /*round_to_pixel=*/true);
      m_refreshed = true;
      return;
    case TemplatePolicy::kFirst:
      return;
    case TemplatePolicy::kHybrid: {
      const double s = ScaleSinceReference();
      if (peak.score < refresh_coherence || s > refresh_scale_ratio ||
          s < 1 / refresh_scale_ratio) {
        Anchor(grey, peak.pixel, /*round_to_pixel=*/false);
        m_refreshed = true;
      }
      return;
    }
  }
}

}  // namespace palace::track
