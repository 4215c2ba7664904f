#include "palace/track/feature_tracker.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "palace/track/feature_selection.hpp"

namespace palace::track {

namespace {

std::string SizeText(int cols, int rows) {
  return std::to_string(cols) + "x" + std::to_string(rows);
}

Status CheckGrey(const cv::Mat& grey) {
  if (grey.empty()) return MakeError(ErrorCode::kInvalidArgument, "the image is empty");
  if (grey.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument,
                     "the image must be 8-bit grey (CV_8UC1), got OpenCV type " +
                         std::to_string(grey.type()) + " with " + std::to_string(grey.channels()) +
                         " channel(s)");
  return Status::Ok();
}

// A homography's value and Jacobian at p.
Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  return q.hnormalized();
}

Eigen::Matrix2d HomographyJacobian(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  const double w = q.z();
  Eigen::Matrix2d J;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      J(i, j) = (H(i, j) * w - q(i) * H(2, j)) / (w * w);
  return J;
}

// The median of v[0, n) (reorders v).
double MedianOf(std::vector<double>& v, int n) {
  const auto mid = v.begin() + n / 2;
  std::nth_element(v.begin(), mid, v.begin() + n);
  double m = *mid;
  if (n % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

// The match moved back toward the prediction along the template's weak axis (edge_eigen_ratio
// in feature_tracker.hpp); *weight: the share of that axis's displacement kept.
Eigen::Vector2d ApertureLimited(const Eigen::Vector2d& match_px,
                                const Eigen::Vector2d& predicted_px,
                                const Eigen::Matrix2d& structure, double ratio, double* weight) {
  *weight = 1;
  if (!(ratio > 0)) return match_px;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(structure);  // ascending
  const double weak = std::max(eig.eigenvalues()(0), 0.0), strong = eig.eigenvalues()(1);
  if (!(strong > 0)) return match_px;
  *weight = std::min(1.0, weak / (ratio * strong));
  const Eigen::Vector2d axis = eig.eigenvectors().col(0);
  return match_px - (1 - *weight) * axis.dot(match_px - predicted_px) * axis;
}

bool Odd(int v) {
  return v % 2 == 1;
}

}  // namespace

const char* ToString(TrackState state) {
  switch (state) {
    case TrackState::kTracking:
      return "tracking";
    case TrackState::kCoasting:
      return "coasting";
    case TrackState::kLost:
      return "lost";
    case TrackState::kReacquired:
      return "reacquired";
  }
  return "?";
}

Status ValidateTrackerOptions(const TrackerOptions& o) {
  auto bad = [](const std::string& what) { return MakeError(ErrorCode::kInvalidArgument, what); };
  if (o.template_side_px < 3 || !Odd(o.template_side_px) || o.template_side_px > 255)
    return bad("template_side_px must be odd in [3, 255], got " +
               std::to_string(o.template_side_px));
  auto window = [&](const char* name, int side) -> Status {
    if (!Odd(side) || side <= o.template_side_px || side > 1023)
      return bad(std::string(name) + " must be odd, larger than template_side_px (" +
                 std::to_string(o.template_side_px) + ") and at most 1023, got " +
                 std::to_string(side));
    return Status::Ok();
  };
  PALACE_RETURN_IF_ERROR(window("search_side_px", o.search_side_px));
  if (o.predicted_search_side_px != 0)
    PALACE_RETURN_IF_ERROR(window("predicted_search_side_px", o.predicted_search_side_px));
  PALACE_RETURN_IF_ERROR(window("reacquire_search_side_px", o.reacquire_search_side_px));
  PALACE_RETURN_IF_ERROR(window("support_search_side_px", o.support_search_side_px));
  if (o.reacquire_search_side_px < o.search_side_px)
    return bad("reacquire_search_side_px (" + std::to_string(o.reacquire_search_side_px) +
               ") must be at least search_side_px (" + std::to_string(o.search_side_px) + ")");
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  auto unit = [](double v) { return v >= 0 && v <= 1; };  // false for NaN
  if (!finite_nonneg(o.max_selection_distance_px))
    return bad("max_selection_distance_px must be finite and ≥ 0");
  if (!finite_nonneg(o.min_eigenvalue)) return bad("min_eigenvalue must be finite and ≥ 0");
  if (!unit(o.min_isotropy)) return bad("min_isotropy must be in [0, 1]");
  if (!unit(o.min_coherence)) return bad("min_coherence must be in [0, 1]");
  if (!unit(o.refresh_coherence)) return bad("refresh_coherence must be in [0, 1]");
  if (!unit(o.reacquire_coherence)) return bad("reacquire_coherence must be in [0, 1]");
  if (!(o.refresh_scale_ratio > 1 && o.refresh_scale_ratio <= 2))
    return bad("refresh_scale_ratio must be in (1, 2] (the reference patch holds a scale of 2)");
  if (o.policy != TemplatePolicy::kReplace && o.policy != TemplatePolicy::kFirst &&
      o.policy != TemplatePolicy::kHybrid)
    return bad("policy is not a TemplatePolicy");
  if (o.lost_after_frames < 1) return bad("lost_after_frames must be ≥ 1");
  if (o.out_of_view_frames < 0) return bad("out_of_view_frames must be ≥ 0");
  if (o.support_points < 0 || o.support_points > 16)
    return bad("support_points must be in [0, 16]");
  if (!finite_nonneg(o.support_inner_px) || !std::isfinite(o.support_outer_px) ||
      o.support_outer_px < o.support_inner_px)
    return bad("support ring must have 0 ≤ support_inner_px ≤ support_outer_px, finite");
  if (o.min_support_consensus < 1) return bad("min_support_consensus must be ≥ 1");
  if (!(o.support_agreement_px > 0) || !std::isfinite(o.support_agreement_px))
    return bad("support_agreement_px must be finite and > 0");
  if (!(o.jump_px > 0) || !std::isfinite(o.jump_px)) return bad("jump_px must be finite and > 0");
  if (!(o.edge_eigen_ratio >= 0 && o.edge_eigen_ratio <= 1))
    return bad("edge_eigen_ratio must be in [0, 1]");
  return Status::Ok();
}

Expected<FeatureTracker> FeatureTracker::Create(const TrackerOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateTrackerOptions(options));
  return FeatureTracker(options);
}

Status FeatureTracker::Initialize(const cv::Mat& grey, const Eigen::Vector2d& requested_px) {
  m_initialized = false;
  PALACE_RETURN_IF_ERROR(CheckGrey(grey));
  const TrackerOptions& o = m_options;
  if (!requested_px.allFinite() || requested_px.x() < -0.5 || requested_px.y() < -0.5 ||
      requested_px.x() > grey.cols - 0.5 || requested_px.y() > grey.rows - 0.5)
    return MakeError(ErrorCode::kInvalidArgument,
                     "requested pixel (" + std::to_string(requested_px.x()) + ", " +
                         std::to_string(requested_px.y()) + ") is outside the " +
                         SizeText(grey.cols, grey.rows) + " image");
  auto feature = SelectFeature(grey, requested_px, o.template_side_px, o.max_selection_distance_px,
                               o.min_isotropy, o.min_eigenvalue);
  if (!feature) return feature.error();
  if (feature->min_eigenvalue < o.min_eigenvalue)
    return MakeError(ErrorCode::kNotFound,
                     "no trackable feature within " + std::to_string(o.max_selection_distance_px) +
                         " px of (" + std::to_string(requested_px.x()) + ", " +
                         std::to_string(requested_px.y()) + "): the best Shi-Tomasi eigenvalue " +
                         std::to_string(feature->min_eigenvalue) + " is below min_eigenvalue " +
                         std::to_string(o.min_eigenvalue) + " (grey levels/px)^2");
  m_size = grey.size();
  m_initial_px = feature->pixel.cast<double>();
  m_initial_eigenvalue = feature->min_eigenvalue;
  const int max_search = std::max(o.reacquire_search_side_px, o.support_search_side_px);
  m_main.Reserve(o.template_side_px, max_search);
  m_main.Anchor(grey, m_initial_px, true);

  const auto ring = SelectRingFeatures(grey, m_initial_px, o.support_inner_px, o.support_outer_px,
                                       o.template_side_px, o.support_points, o.template_side_px,
                                       o.min_eigenvalue, o.min_isotropy);
  m_supports.clear();
  m_supports.resize(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    Support& s = m_supports[i];
    s.tracker.Reserve(o.template_side_px, o.support_search_side_px);
    s.pixel = ring[i].pixel.cast<double>();
    s.tracker.Anchor(grey, s.pixel, true);
    s.offset_px = s.pixel - m_initial_px;
    s.active = true;
    s.misses = 0;
  }
  m_votes_x.assign(m_supports.size(), 0.0);
  m_votes_y.assign(m_supports.size(), 0.0);
  m_position = m_initial_px;
  m_velocity.setZero();
  m_frames_without_position = 0;
  m_frames_out_of_view = 0;
  m_last = TrackResult{};
  m_last.pixel = m_position;
  m_last.predicted_px = m_position;
  m_last.coherence = 1;
  m_last.supports_active = static_cast<int>(m_supports.size());
  m_initialized = true;
  return Status::Ok();
}

// Update's stage 1: the homography (given, or K R K⁻¹), else constant velocity; the local
// affine.
Expected<FeatureTracker::Motion> FeatureTracker::PredictMotion(
    const TrackPrediction* prediction) const {
  Motion motion;
  if (prediction != nullptr) {
    if (prediction->H_cur_from_prev) {
      motion.H = *prediction->H_cur_from_prev;
    } else if (prediction->R_cur_from_prev) {
      motion.H = prediction->K * *prediction->R_cur_from_prev * prediction->K.inverse();
    }
    const double c = std::cos(prediction->rotation_rad), s = std::sin(prediction->rotation_rad);
    motion.S << c, -s, s, c;
    motion.S *= prediction->scale;
    if (!motion.S.allFinite() || !(prediction->scale > 0) || (motion.H && !motion.H->allFinite()))
      return MakeError(ErrorCode::kInvalidArgument,
                       "the prediction must be finite with a positive scale");
  }
  motion.predicted_px =
      motion.H ? ApplyHomography(*motion.H, m_position) : Eigen::Vector2d(m_position + m_velocity);
  motion.A_main =
      motion.H ? Eigen::Matrix2d(motion.S * HomographyJacobian(*motion.H, m_position)) : motion.S;
  return motion;
}

// Stage 3: the supports, each predicted by the feature's motion, and their consensus.
FeatureTracker::Consensus FeatureTracker::MatchSupports(const cv::Mat& grey, const Motion& motion) {
  const TrackerOptions& o = m_options;
  int votes = 0;
  const int n_support = static_cast<int>(m_supports.size());
  for (int i = 0; i < n_support; ++i) {
    Support& s = m_supports[i];
    if (!s.active) continue;
    const Eigen::Vector2d offset = motion.A_main * s.offset_px;
    const Eigen::Vector2d s_predicted = motion.predicted_px + offset;
    const Eigen::Matrix2d A_s =
        motion.H ? Eigen::Matrix2d(motion.S * HomographyJacobian(*motion.H, s.pixel)) : motion.S;
    s.tracker.Predict(A_s);
    s.offset_px = offset;
    NccPeak peak;
    if (s.tracker.Match(grey, s_predicted, o.support_search_side_px, &peak) && !peak.on_border &&
        peak.score >= o.min_coherence) {
      double weight = 1;
      if (m_caller_predicted)
        peak.pixel = ApertureLimited(peak.pixel, s_predicted, s.tracker.template_structure(),
                                     o.edge_eigen_ratio, &weight);
      s.pixel = peak.pixel;
      s.misses = 0;
      m_votes_x[votes] = peak.pixel.x() - offset.x();
      m_votes_y[votes] = peak.pixel.y() - offset.y();
      ++votes;
      s.tracker.Accept(grey, peak, o.policy, o.refresh_coherence, o.refresh_scale_ratio);
    } else {
      s.pixel = s_predicted;
      if (++s.misses > o.lost_after_frames) s.active = false;
    }
  }
  Consensus consensus;
  if (votes >= o.min_support_consensus) {
    // Median per axis (scratch copies: nth_element reorders), then the supports near it.
    const Eigen::Vector2d median(MedianOf(m_votes_x, votes), MedianOf(m_votes_y, votes));
    Eigen::Vector2d sum(0, 0);
    for (int i = 0; i < n_support; ++i) {
      const Support& s = m_supports[i];
      if (!s.active || s.misses != 0) continue;
      const Eigen::Vector2d vote = s.pixel - s.offset_px;
      if ((vote - median).norm() <= o.support_agreement_px) {
        sum += vote;
        ++consensus.agreeing;
      }
    }
    consensus.firm = consensus.agreeing >= o.min_support_consensus;
    if (consensus.firm) consensus.pixel = sum / consensus.agreeing;
  }
  return consensus;
}

// The feature's template round p lies wholly inside the image.
bool FeatureTracker::TemplateInView(const Eigen::Vector2d& p) const {
  const double half = 0.5 * (m_options.template_side_px - 1);
  return p.allFinite() && p.x() >= half && p.y() >= half && p.x() <= m_size.width - 1 - half &&
         p.y() <= m_size.height - 1 - half;
}

// Stage 4: the state and the position.
TrackResult FeatureTracker::Settle(const cv::Mat& grey, const Motion& motion, bool main_ok,
                                   const NccPeak& main_peak, bool main_was_missing,
                                   const Consensus& consensus) {
  const TrackerOptions& o = m_options;
  TrackResult result;
  result.coherence = std::max(0.0, main_peak.score);
  result.predicted_px = motion.predicted_px;
  Eigen::Vector2d position = motion.predicted_px;
  bool observed = true;
  if (main_ok) {
    position = main_peak.pixel;
    result.state = main_was_missing ? TrackState::kReacquired : TrackState::kTracking;
    m_main.Accept(grey, main_peak, o.policy, o.refresh_coherence, o.refresh_scale_ratio);
    result.template_refreshed = m_main.refreshed();
    // The supports' offsets as measured now.
    for (Support& s : m_supports)
      if (s.active && s.misses == 0) s.offset_px = s.pixel - position;
  } else if (consensus.firm) {
    position = consensus.pixel;
    result.state = TrackState::kCoasting;
    result.support_used = consensus.agreeing;
  } else {
    observed = false;
    if (!TemplateInView(motion.predicted_px) && m_caller_predicted &&
        m_frames_out_of_view < o.out_of_view_frames) {
      ++m_frames_out_of_view;
      result.state = TrackState::kCoasting;
    } else {
      ++m_frames_without_position;
      result.state = m_frames_without_position >= o.lost_after_frames ? TrackState::kLost
                                                                      : TrackState::kCoasting;
    }
  }
  if (observed) {
    // Constant velocity from the last observed position (over the frames skipped since).
    m_velocity = (position - m_position) / 1.0;
    m_frames_without_position = 0;
    m_frames_out_of_view = 0;
  } else if (result.state == TrackState::kLost) {
    m_velocity.setZero();  // no extrapolating a lost feature: search round where it was
  }
  m_position = position;
  result.pixel = position;
  result.scale_since_reference = m_main.ScaleSinceReference();
  for (const Support& s : m_supports)
    result.supports_active += s.active ? 1 : 0;
  return result;
}

Expected<TrackResult> FeatureTracker::Update(const cv::Mat& grey,
                                             const TrackPrediction* prediction) {
  if (!m_initialized)
    return MakeError(ErrorCode::kInvalidArgument, "Update before a successful Initialize");
  PALACE_RETURN_IF_ERROR(CheckGrey(grey));
  if (grey.size() != m_size)
    return MakeError(ErrorCode::kInvalidArgument, "the image is " + SizeText(grey.cols, grey.rows) +
                                                      " but the tracker was initialised on a " +
                                                      SizeText(m_size.width, m_size.height) +
                                                      " image");
  const TrackerOptions& o = m_options;
  const bool was_lost = m_last.state == TrackState::kLost;
  const bool main_was_missing =
      m_last.state == TrackState::kCoasting || m_last.state == TrackState::kLost;
  auto motion = PredictMotion(prediction);
  if (!motion) return motion.error();
  m_caller_predicted = prediction != nullptr && (prediction->H_cur_from_prev.has_value() ||
                                                 prediction->R_cur_from_prev.has_value());

  // 2. The feature's match (over the wider window while lost).
  m_main.Predict(motion->A_main);
  NccPeak main_peak;
  // The caller's prediction narrows the window while the feature was matched in the frame
  // before; after a miss the prediction has run on unchecked, and the full window looks again.
  const bool narrow = m_caller_predicted && o.predicted_search_side_px != 0 && !main_was_missing;
  const int search = was_lost ? o.reacquire_search_side_px
                     : narrow ? o.predicted_search_side_px
                              : o.search_side_px;
  const double needed = was_lost ? o.reacquire_coherence : o.min_coherence;
  // A best score on the effective window's edge is no peak: the true one may lie beyond (the
  // feature moved further than the window, or its template left the image).
  // A feature whose predicted template leaves the image is not matched at all: what matches
  // there is a look-alike at the image's edge (the campaign's tracker slips: a site near the
  // top edge as the vehicle pitched to start centring, matched 36 px from its prediction).
  bool main_ok = TemplateInView(motion->predicted_px) &&
                 m_main.Match(grey, motion->predicted_px, search, &main_peak) &&
                 !main_peak.on_border && main_peak.score >= needed;

  double aperture_weight = 1;
  if (main_ok && m_caller_predicted)
    main_peak.pixel =
        ApertureLimited(main_peak.pixel, motion->predicted_px, m_main.template_structure(),
                        o.edge_eigen_ratio, &aperture_weight);

  const Consensus consensus = MatchSupports(grey, *motion);
  // A match far from a firm consensus is a jump (a look-alike, a partial occlusion).
  if (main_ok && consensus.firm && (main_peak.pixel - consensus.pixel).norm() > o.jump_px)
    main_ok = false;
  m_last = Settle(grey, *motion, main_ok, main_peak, main_was_missing, consensus);
  m_last.aperture_weight = aperture_weight;
  return m_last;
}

}  // namespace palace::track
