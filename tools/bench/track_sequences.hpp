// Synthetic image sequences with exact truth for the tracker's tests and its bench: frames are
// affine warps of one base image (cv::warpAffine, bilinear), so where any base point lies in
// every frame is known exactly. Header-only (tests include it as "bench/track_sequences.hpp").
//   HoverJitter  small random shifts (±3 px) and rotations (±2°) about a fixed view
//   Zoom         the view magnified 4× (0.5 → 2 of the base) over n frames: a 12 m → 1.5 m
//                descent seen straight down; frames below the base's scale are low-passed first
//   Yaw          the view rotated 1° a frame about the image centre
//   Brightness   hover jitter with the gain (0.6–1.4) and offset (±30 grey levels) varying
// Each frame k comes with M_k (base px → frame px) and the prediction a caller would have: the
// scale and rotation since frame k − 1, and for Yaw the camera rotation with its K.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "palace/track/feature_tracker.hpp"

namespace palace::track::sequences {

struct Frame {
  cv::Mat grey;
  Eigen::Matrix<double, 2, 3> M;  // base px → frame px
  TrackPrediction prediction;     // what changed since the previous frame
};

struct Sequence {
  std::string name;
  std::vector<Frame> frames;
  // Where a frame-0 pixel lies in frame k.
  Eigen::Vector2d Truth(int k, const Eigen::Vector2d& p0) const {
    const Eigen::Matrix<double, 2, 3>& M0 = frames[0].M;
    const Eigen::Vector2d base = M0.leftCols<2>().inverse() * (p0 - M0.col(2));
    return frames[static_cast<std::size_t>(k)].M.leftCols<2>() * base +
           frames[static_cast<std::size_t>(k)].M.col(2);
  }
};

inline const cv::Size kFrameSize(320, 240);

// The frame-k affine: scale s and rotation θ about the base point c_base, which lands at the
// frame's centre plus t.
inline Eigen::Matrix<double, 2, 3> SimilarityAbout(const Eigen::Vector2d& c_base, double s,
                                                   double theta_rad, const Eigen::Vector2d& t) {
  Eigen::Matrix2d R;
  R << std::cos(theta_rad), -std::sin(theta_rad), std::sin(theta_rad), std::cos(theta_rad);
  Eigen::Matrix<double, 2, 3> M;
  M.leftCols<2>() = s * R;
  const Eigen::Vector2d centre(0.5 * (kFrameSize.width - 1), 0.5 * (kFrameSize.height - 1));
  M.col(2) = centre + t - s * R * c_base;
  return M;
}

inline cv::Mat Warp(const cv::Mat& base, const Eigen::Matrix<double, 2, 3>& M, double gain = 1,
                    double offset = 0) {
  const double s = std::sqrt(std::abs(M.leftCols<2>().determinant()));
  cv::Mat src = base;
  if (s < 1) {  // low-pass before shrinking (about a Gaussian anti-alias of the new pixel)
    const double sigma = 0.5 * std::sqrt(1 / (s * s) - 1);
    cv::GaussianBlur(base, src, cv::Size(0, 0), sigma);
  }
  const cv::Matx23d m(M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2));
  cv::Mat out;
  cv::warpAffine(src, out, m, kFrameSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  if (gain != 1 || offset != 0) out.convertTo(out, CV_8U, gain, offset);
  return out;
}

inline Eigen::Vector2d BaseCentre(const cv::Mat& base) {
  return {0.5 * (base.cols - 1), 0.5 * (base.rows - 1)};
}

inline Sequence HoverJitter(const cv::Mat& base, int n, unsigned seed, bool brightness = false) {
  Sequence seq;
  seq.name = brightness ? "brightness" : "hover jitter";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-3, 3), turn(-2, 2), gain(0.6, 1.4), offset(-30, 30);
  double previous_theta = 0;
  for (int k = 0; k < n; ++k) {
    const double theta = k == 0 ? 0 : turn(rng) * std::numbers::pi / 180;
    const Eigen::Vector2d t =
        k == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(shift(rng), shift(rng));
    Frame f;
    f.M = SimilarityAbout(BaseCentre(base), 1, theta, t);
    f.grey = brightness && k > 0 ? Warp(base, f.M, gain(rng), offset(rng)) : Warp(base, f.M);
    f.prediction.rotation_rad = theta - previous_theta;  // (used only where a test says so)
    previous_theta = theta;
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

inline Sequence Zoom(const cv::Mat& base, int n, double total = 4) {
  Sequence seq;
  seq.name = "4x zoom";
  double previous = 0.5;
  for (int k = 0; k < n; ++k) {
    const double s = 0.5 * std::pow(total, k / double(n - 1));
    Frame f;
    f.M = SimilarityAbout(BaseCentre(base), s, 0, Eigen::Vector2d::Zero());
    f.grey = Warp(base, f.M);
    f.prediction.scale = s / previous;
    previous = s;
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

// The camera's intrinsics for Yaw: f = 300 px, the principal point at the frame's centre.
inline Eigen::Matrix3d YawK() {
  Eigen::Matrix3d K;
  K << 300, 0, 0.5 * (kFrameSize.width - 1), 0, 300, 0.5 * (kFrameSize.height - 1), 0, 0, 1;
  return K;
}

inline Sequence Yaw(const cv::Mat& base, int n, double degrees_per_frame = 1) {
  Sequence seq;
  seq.name = "30 deg yaw";
  const double step = degrees_per_frame * std::numbers::pi / 180;
  for (int k = 0; k < n; ++k) {
    Frame f;
    f.M = SimilarityAbout(BaseCentre(base), 1, k * step, Eigen::Vector2d::Zero());
    f.grey = Warp(base, f.M);
    // The image turns by +step about the principal point: a rotation about the optical axis.
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    R(0, 0) = R(1, 1) = std::cos(step);
    R(0, 1) = -std::sin(step);
    R(1, 0) = std::sin(step);
    f.prediction.R_cur_from_prev = R;
    f.prediction.K = YawK();
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

// Errors against the truth over a run (frames 1 … n − 1).
struct RunStats {
  double mean_error_px = 0, final_error_px = 0, max_error_px = 0;
  int frames = 0, coasting = 0, lost = 0, refreshes = 0;
  Eigen::Vector2d start_px{0, 0};  // the feature tracked (frame 0)
  std::string error;               // non-empty: the run failed
};

inline void AddError(RunStats* st, double e) {
  st->mean_error_px += e;
  st->max_error_px = std::max(st->max_error_px, e);
  st->final_error_px = e;
  ++st->frames;
}

// palace's tracker from the feature nearest requested_px in frame 0; the frames' predictions
// passed when with_prediction.
inline RunStats RunPalace(const Sequence& seq, const TrackerOptions& options,
                          const Eigen::Vector2d& requested_px, bool with_prediction) {
  RunStats st;
  auto tracker = FeatureTracker::Create(options);
  if (!tracker) return st.error = tracker.error().message, st;
  if (Status s = tracker->Initialize(seq.frames[0].grey, requested_px); !s)
    return st.error = s.error().message, st;
  st.start_px = tracker->initial_px();
  for (std::size_t k = 1; k < seq.frames.size(); ++k) {
    auto r =
        tracker->Update(seq.frames[k].grey, with_prediction ? &seq.frames[k].prediction : nullptr);
    if (!r) return st.error = r.error().message, st;
    st.coasting += r->state == TrackState::kCoasting ? 1 : 0;
    st.lost += r->state == TrackState::kLost ? 1 : 0;
    st.refreshes += r->template_refreshed ? 1 : 0;
    AddError(&st, (r->pixel - seq.Truth(static_cast<int>(k), st.start_px)).norm());
  }
  if (st.frames > 0) st.mean_error_px /= st.frames;
  return st;
}

// The thesis's tracker with OpenCV: cv::matchTemplate (TM_CCOEFF_NORMED) of the template over
// the search window round the last position, cv::minMaxLoc's integer peak, and the matched
// region replacing the template every frame (§2.2 step 5).
inline RunStats RunOpenCvReplace(const Sequence& seq, int template_side, int search_side,
                                 const Eigen::Vector2d& start_px) {
  RunStats st;
  st.start_px = start_px;
  const int h = template_side / 2, sh = search_side / 2;
  cv::Point p(static_cast<int>(std::lround(start_px.x())),
              static_cast<int>(std::lround(start_px.y())));
  const cv::Rect image(0, 0, kFrameSize.width, kFrameSize.height);
  cv::Mat tmpl =
      seq.frames[0].grey(cv::Rect(p.x - h, p.y - h, template_side, template_side)).clone();
  cv::Mat scores;
  for (std::size_t k = 1; k < seq.frames.size(); ++k) {
    const cv::Mat& g = seq.frames[k].grey;
    const cv::Rect window = cv::Rect(p.x - sh, p.y - sh, search_side, search_side) & image;
    if (window.width >= template_side && window.height >= template_side) {
      cv::matchTemplate(g(window), tmpl, scores, cv::TM_CCOEFF_NORMED);
      double best = 0;
      cv::Point loc;
      cv::minMaxLoc(scores, nullptr, &best, nullptr, &loc);
      if (best > 0) {
        p = cv::Point(window.x + loc.x + h, window.y + loc.y + h);
        g(cv::Rect(p.x - h, p.y - h, template_side, template_side)).copyTo(tmpl);
      }
    }
    AddError(&st, (Eigen::Vector2d(p.x, p.y) - seq.Truth(static_cast<int>(k), start_px)).norm());
  }
  if (st.frames > 0) st.mean_error_px /= st.frames;
  return st;
}

}  // namespace palace::track::sequences
