// One tracked point: its reference patch, the affine warp of that patch into the current view,
// the NCC match of the warped template (thesis §2.2 steps 3–5) and its sub-pixel refinement.
// FeatureTracker runs one for the feature and one per support point.
//
// The reference is a patch of side 2·T + 1 (T the template side) copied from an image at an
// integer anchor q; the point itself lies at q + offset (|offset| ≤ ½ px), so taking a reference
// never interpolates. A_cur_from_ref maps offsets in the patch to offsets in the current image
// (scale, rotation, a homography's local affine, accumulated from the predictions since the
// patch was taken); the template is the patch resampled through it (bilinear). A scale of up to
// 2 either way and any rotation stay inside the patch.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/track/ncc_matcher.hpp"
#include "palace/track/template_policy.hpp"

namespace palace::track {

class PointTracker {
 public:
  // Buffers for a template side and the largest search window (allocates; later calls do not).
  void Reserve(int template_side, int max_search_side);

  // Takes the reference from grey at point_px (the patch at its nearest pixel, the fraction kept
  // as the offset; round_to_pixel forgets the fraction, as the thesis did). The warp is reset.
  void Anchor(const cv::Mat& grey, const Eigen::Vector2d& point_px, bool round_to_pixel);

  // Composes a frame's predicted local affine (current from previous) onto the warp.
  void Predict(const Eigen::Matrix2d& A_cur_from_prev) { m_A = A_cur_from_prev * m_A; }

  // Matches the warped template over the window centred on predicted_px. peak->pixel is the
  // point's position (the template centre plus the warped offset). False if no position fits.
  bool Match(const cv::Mat& grey, const Eigen::Vector2d& predicted_px, int search_side,
             NccPeak* peak);

  // The policy's template update after an accepted match.
  void Accept(const cv::Mat& grey, const NccPeak& peak, TemplatePolicy policy,
              double refresh_coherence, double refresh_scale_ratio);

  const Eigen::Matrix2d& A_cur_from_ref() const { return m_A; }
  // sqrt|det A|: the scale of the current view over the reference's.
  double ScaleSinceReference() const;
  bool refreshed() const { return m_refreshed; }
  // The structure tensor Σ ∇T ∇Tᵀ of the template of the last Match (its interior), in the
  // current image's axes: its eigenvalues say how sharply the match is fixed along each axis.
  const Eigen::Matrix2d& template_structure() const { return m_structure; }
  int template_side() const { return m_side; }

 private:
  void BuildTemplate();
  void TemplateGradients();
  void RefineTranslation(const cv::Mat& grey, NccPeak* peak);

  int m_side = 0, m_patch_side = 0;
  std::vector<float> m_patch;      // reference, patch_side², row-major
  std::vector<float> m_template;   // side², this frame's warped template
  Eigen::Vector2d m_offset{0, 0};  // the point in the patch, from its centre, px
  Eigen::Matrix2d m_A = Eigen::Matrix2d::Identity();
  std::vector<float> m_grad_x, m_grad_y, m_sample;  // refinement, (side − 2)² each
  Eigen::Matrix2d m_structure = Eigen::Matrix2d::Zero();
  double m_t_mean = 0, m_t_sd = 0;  // the template interior's mean and deviation
  NccMatcher m_matcher;
  bool m_refreshed = false;
};

}  // namespace palace::track
