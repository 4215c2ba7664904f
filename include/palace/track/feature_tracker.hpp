// The feature tracker of thesis §2.2, with the robustness of ch. 6's future-work list: a kept
// (and refreshed) reference template instead of replace-each-frame drift, a search window
// centred on a prediction (the attitude's rotation, or constant velocity), a template warped by
// the predicted scale and rotation (4× zoom in a 12 m → 1.5 m descent, yaw), support points
// that carry the feature through an occlusion, and explicit tracking / coasting / lost /
// reacquired states instead of pressing on at low coherence.
//
// Per frame (Update):
//   1. predict the feature's pixel: the homography of the prediction (K R K⁻¹ for a rotation,
//      or one given), else constant velocity; and the template's local affine (the homography's
//      Jacobian there, times the given scale and in-plane rotation);
//   2. match the warped reference over the search window by NCC (ncc_matcher.hpp), and each
//      support point over its own smaller window;
//   3. the support points' consensus (the median of each one's position less its offset to the
//      feature) is the feature's position when its own match fails or jumps away from it;
//   4. below min_coherence with no consensus the frame is skipped (coasting, the position is the
//      prediction); after lost_after_frames such frames the state is lost and the search
//      widens to reacquire_search_side_px around the prediction, matching the reference.
// Pixels and frames as in docs/conventions.md; the requirements and figures: docs/tracking.md.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/track/point_tracker.hpp"
#include "palace/track/template_policy.hpp"

namespace palace::track {

struct TrackerOptions {
  // Windows, odd, px (thesis §4.2.4: 21 and 81, an effective window of 61).
  int template_side_px = 21;
  int search_side_px = 81;
  // The search window, odd, px, when the caller predicts the motion (a homography or rotation
  // from the navigation's poses): a smaller window keeps the match near a good prediction, off
  // look-alikes a window away (0: search_side_px).
  int predicted_search_side_px = 0;
  // Initialisation: the feature may move this far from the requested pixel, and must have a
  // Shi–Tomasi value of at least min_eigenvalue, (grey levels/px)².
  double max_selection_distance_px = 15;
  double min_eigenvalue = 10;
  // Features and supports at least this isotropic (λ_min / λ_max, feature_selection.hpp) are
  // chosen before the others — off a painted line, along which NCC slides. 0: Shi–Tomasi
  // alone, as the thesis.
  double min_isotropy = 0;
  // Coherence = max(0, NCC). Below min_coherence a match is not an update (thesis: 0).
  double min_coherence = 0.6;
  TemplatePolicy policy = TemplatePolicy::kHybrid;
  // kHybrid: the reference is re-taken when its coherence drops below refresh_coherence or the
  // predicted scale since it was taken leaves [1/ratio, ratio].
  double refresh_coherence = 0.85;
  double refresh_scale_ratio = 1.3;
  // Consecutive frames without a position (no match, no consensus) before kLost.
  int lost_after_frames = 5;
  // A feature whose predicted template is not wholly inside the image is not matched (what
  // matches at the edge is a look-alike). While the caller's prediction (a homography or
  // rotation) puts it there, frames are out of view, not misses: it coasts on the prediction
  // for up to this many frames (a helicopter pitching to start a move swings a feature near
  // the image's edge out for a moment), then counts as lost. 0: out of view is a miss like any
  // other.
  int out_of_view_frames = 30;
  // While lost: the search window round the prediction, odd, px, and the coherence a match
  // needs to count as reacquired.
  int reacquire_search_side_px = 161;
  double reacquire_coherence = 0.75;
  // Support points: how many, chosen (Shi–Tomasi, at least min_eigenvalue, template_side_px
  // apart) in the ring [inner, outer] px round the feature; their search window, odd, px.
  int support_points = 6;
  double support_inner_px = 22;
  double support_outer_px = 45;
  int support_search_side_px = 61;
  // A consensus needs this many supports within support_agreement_px of their median; the
  // feature's own match further than jump_px from a consensus is rejected as a jump.
  int min_support_consensus = 3;
  double support_agreement_px = 1.5;
  double jump_px = 3;
  // The aperture problem: along an edge NCC's peak is flat and the match slides (a painted line
  // that fills the template a few metres up slid the campaign's feature metres along it). With
  // the caller's prediction (a homography or rotation), a match's displacement from it along
  // its template's weak axis is kept in proportion min(1, λ_weak / (edge_eigen_ratio ·
  // λ_strong)), λ the eigenvalues of the template's structure tensor: whole on texture, none on
  // a clean edge, whose position along itself is then the prediction's. 0: off.
  double edge_eigen_ratio = 0;
};

// Every option's domain, the first violation named.
Status ValidateTrackerOptions(const TrackerOptions& options);

enum class TrackState {
  kTracking,    // the feature's template matched
  kCoasting,    // not matched: the position is the support consensus or the prediction
  kLost,        // lost_after_frames without any position; the search is widened
  kReacquired,  // matched again after coasting or lost (the first such frame)
};
const char* ToString(TrackState state);

// What the caller knows of the motion since the previous frame (all optional).
struct TrackPrediction {
  // The camera's rotation, camera frame (v_cur = R_cur_from_prev v_prev), with the pinhole
  // intrinsics K (fx, fy, cx, cy in px): the rotation-only homography K R K⁻¹ moves points.
  std::optional<Eigen::Matrix3d> R_cur_from_prev;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  // Or any image homography, current from previous pixels (used instead of K R K⁻¹).
  std::optional<Eigen::Matrix3d> H_cur_from_prev;
  // The feature's apparent size now over its size before (range before / range now for a
  // ground point seen straight down), and the image's in-plane rotation about the feature
  // (image axes x right, y down: positive turns +x toward +y), beyond the homography's.
  double scale = 1;
  double rotation_rad = 0;
};

struct TrackResult {
  Eigen::Vector2d pixel{0, 0};  // the feature, image px
  double coherence = 0;         // max(0, NCC) of the feature's match, [0, 1]
  TrackState state = TrackState::kTracking;
  int support_used = 0;     // supports in the consensus that gave the position, or 0
  int supports_active = 0;  // supports still tracked
  Eigen::Vector2d predicted_px{0, 0};
  bool template_refreshed = false;  // the feature's reference was re-taken this frame
  double scale_since_reference = 1;
  // The share of the match's displacement from the prediction kept along its template's weak
  // axis (1: all of it; below 1: an edge, see edge_eigen_ratio).
  double aperture_weight = 1;
};

class FeatureTracker {
 public:
  static Expected<FeatureTracker> Create(const TrackerOptions& options);

  // Chooses the feature near requested_px in grey (CV_8UC1) and its support points, and takes
  // their templates. Errors: an empty or non-8-bit image, a pixel outside it, no template that
  // fits, a best Shi–Tomasi value below min_eigenvalue (the message gives it).
  Status Initialize(const cv::Mat& grey, const Eigen::Vector2d& requested_px);

  // Tracks into the next frame (same size and type as the first). Allocates nothing after the
  // first call.
  Expected<TrackResult> Update(const cv::Mat& grey, const TrackPrediction* prediction = nullptr);

  const TrackerOptions& options() const { return m_options; }
  // The feature chosen at Initialize (px) and its Shi–Tomasi value.
  const Eigen::Vector2d& initial_px() const { return m_initial_px; }
  double initial_eigenvalue() const { return m_initial_eigenvalue; }
  const TrackResult& last() const { return m_last; }

 private:
  explicit FeatureTracker(const TrackerOptions& options) : m_options(options) {}

  struct Support {
    PointTracker tracker;
    Eigen::Vector2d pixel{0, 0};
    Eigen::Vector2d offset_px{0, 0};  // support − feature, current image
    bool active = false;
    int misses = 0;
  };
  // Update's stages (feature_tracker.cpp).
  struct Motion {
    std::optional<Eigen::Matrix3d> H;                      // the image-to-image homography, if any
    Eigen::Matrix2d S = Eigen::Matrix2d::Identity();       // the predicted scale and rotation
    Eigen::Vector2d predicted_px{0, 0};                    // where the feature should be
    Eigen::Matrix2d A_main = Eigen::Matrix2d::Identity();  // its template's local affine
  };
  struct Consensus {
    bool firm = false;
    int agreeing = 0;
    Eigen::Vector2d pixel{0, 0};
  };
  Expected<Motion> PredictMotion(const TrackPrediction* prediction) const;
  Consensus MatchSupports(const cv::Mat& grey, const Motion& motion);
  bool TemplateInView(const Eigen::Vector2d& p) const;
  TrackResult Settle(const cv::Mat& grey, const Motion& motion, bool main_ok,
                     const NccPeak& main_peak, bool main_was_missing, const Consensus& consensus);

  TrackerOptions m_options;
  bool m_initialized = false;
  cv::Size m_size;
  PointTracker m_main;
  std::vector<Support> m_supports;
  std::vector<double> m_votes_x, m_votes_y;  // consensus scratch, support_points each
  Eigen::Vector2d m_initial_px{0, 0};
  double m_initial_eigenvalue = 0;
  Eigen::Vector2d m_position{0, 0}, m_velocity{0, 0};
  int m_frames_without_position = 0;
  int m_frames_out_of_view = 0;
  bool m_caller_predicted = false;  // this frame's prediction came from the caller
  TrackResult m_last;
};

}  // namespace palace::track
