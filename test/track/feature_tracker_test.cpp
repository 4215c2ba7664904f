#include "palace/track/feature_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "heap_count.hpp"
#include "texture.hpp"

namespace palace::track {
namespace {

using testing::Texture;

// The texture translated by (dx, dy) px (bicubic), the truth of a frame-0 point p being p + d.
cv::Mat Shifted(const cv::Mat& image, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d m(1, 0, dx, 0, 1, dy);
  cv::warpAffine(image, out, m, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

TEST(TrackerOptions, DefaultsAreValidAndEachBadValueIsNamed) {
  EXPECT_TRUE(ValidateTrackerOptions(TrackerOptions{}));
  auto expect_bad = [](TrackerOptions o, const char* name) {
    const Status s = ValidateTrackerOptions(o);
    ASSERT_FALSE(s) << name;
    EXPECT_NE(s.error().message.find(name), std::string::npos) << s.error().message;
    EXPECT_FALSE(FeatureTracker::Create(o));
  };
  TrackerOptions o;
  o.template_side_px = 20;
  expect_bad(o, "template_side_px");
  o = {};
  o.search_side_px = 21;
  expect_bad(o, "search_side_px");
  o = {};
  o.search_side_px = 80;
  expect_bad(o, "search_side_px");
  o = {};
  o.min_coherence = std::nan("");
  expect_bad(o, "min_coherence");
  o = {};
  o.refresh_scale_ratio = 3;
  expect_bad(o, "refresh_scale_ratio");
  o = {};
  o.lost_after_frames = 0;
  expect_bad(o, "lost_after_frames");
  o = {};
  o.reacquire_search_side_px = 61;
  expect_bad(o, "reacquire_search_side_px");
  o = {};
  o.out_of_view_frames = -1;
  expect_bad(o, "out_of_view_frames");
  o = {};
  o.min_isotropy = 1.5;
  expect_bad(o, "min_isotropy");
  o = {};
  o.edge_eigen_ratio = -0.1;
  expect_bad(o, "edge_eigen_ratio");
}

TEST(FeatureTracker, BadInputsAreClearErrors) {
  auto t = FeatureTracker::Create(TrackerOptions{});
  ASSERT_TRUE(t);
  const cv::Mat image = Texture(160, 120, 1);
  EXPECT_FALSE(t->Update(image));  // before Initialize
  Status s = t->Initialize(cv::Mat(), Eigen::Vector2d(10, 10));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("empty"), std::string::npos);
  cv::Mat colour;
  cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  s = t->Initialize(colour, Eigen::Vector2d(10, 10));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("8-bit grey"), std::string::npos);
  s = t->Initialize(image, Eigen::Vector2d(200, 10));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("outside the 160x120 image"), std::string::npos);
  // A featureless region: the message gives the best eigenvalue found.
  cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(90));
  s = t->Initialize(flat, Eigen::Vector2d(80, 60));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
  EXPECT_NE(s.error().message.find("best Shi-Tomasi eigenvalue 0.000000"), std::string::npos)
      << s.error().message;
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(80, 60)));
  auto r = t->Update(Texture(200, 120, 1));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("200x120"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("160x120"), std::string::npos) << r.error().message;
  TrackPrediction bad;
  bad.scale = 0;
  EXPECT_FALSE(t->Update(image, &bad));
}

// R1: the feature may move from the request, never beyond max_selection_distance_px.
TEST(FeatureTracker, ChoosesAFeatureWithinTheAllowedDistance) {
  const cv::Mat image = Texture(200, 160, 2);
  TrackerOptions o;
  o.max_selection_distance_px = 6;
  auto t = FeatureTracker::Create(o);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(100.4, 80.2)));
  EXPECT_LE((t->initial_px() - Eigen::Vector2d(100.4, 80.2)).norm(), 6);
  EXPECT_GE(t->initial_eigenvalue(), o.min_eigenvalue);
}

// R2, R4: sub-pixel translations, constant velocity predicting the next.
TEST(FeatureTracker, TracksSubPixelTranslationsWithConstantVelocity) {
  const cv::Mat image = Texture(320, 240, 4);
  auto t = FeatureTracker::Create(TrackerOptions{});
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 120)));
  const Eigen::Vector2d p0 = t->initial_px(), v(3.3, -1.7);
  double worst = 0;
  for (int k = 1; k <= 20; ++k) {
    auto r = t->Update(Shifted(image, k * v.x(), k * v.y()));
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->state, TrackState::kTracking);
    worst = std::max(worst, (r->pixel - (p0 + k * v)).norm());
    if (k > 2) {
      EXPECT_LT((r->predicted_px - (p0 + k * v)).norm(), 0.5);
    }
  }
  EXPECT_LT(worst, 0.15);
}

// R6: a bar over the feature (no supports): coasting, then lost after lost_after_frames, then
// reacquired within 1 px once the bar has passed.
TEST(FeatureTracker, OcclusionCoastsThenLosesThenReacquires) {
  const cv::Mat image = Texture(320, 240, 5);
  TrackerOptions o;
  o.support_points = 0;
  auto t = FeatureTracker::Create(o);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 120)));
  const Eigen::Vector2d p0 = t->initial_px(), v(0.6, 0.3);
  std::vector<TrackState> states;
  TrackResult last;
  for (int k = 1; k <= 30; ++k) {
    cv::Mat frame = Shifted(image, k * v.x(), k * v.y());
    const Eigen::Vector2d truth = p0 + k * v;
    if (k >= 10 && k < 20) {  // a 40 px bar moving right 1 px a frame, covering the template
      const int x = static_cast<int>(truth.x()) + (k - 15) - 20;
      frame(cv::Rect(x, 0, 40, frame.rows)).setTo(128);
    }
    auto r = t->Update(frame);
    ASSERT_TRUE(r) << r.error().message;
    states.push_back(r->state);
    if (k < 10) {
      EXPECT_EQ(r->state, TrackState::kTracking) << k;
    }
    if (k == 20) {
      EXPECT_EQ(r->state, TrackState::kReacquired);
      EXPECT_LT((r->pixel - truth).norm(), 1.0);
    }
    last = *r;
  }
  EXPECT_EQ(states[9], TrackState::kCoasting);  // frame 10
  EXPECT_EQ(states[9 + o.lost_after_frames - 1], TrackState::kLost);
  EXPECT_EQ(states[18], TrackState::kLost);  // frame 19
  EXPECT_EQ(last.state, TrackState::kTracking);
  EXPECT_LT((last.pixel - (p0 + 30 * v)).norm(), 0.2);
}

// A feature that the caller's prediction (a homography) carries out of the image and back is
// out of view, not lost: it coasts on the prediction and is matched again on its return; with
// out_of_view_frames = 0 the same frames lose it.
TEST(FeatureTracker, AFeaturePredictedOutOfViewCoastsAndIsMatchedOnItsReturn) {
  const cv::Mat image = Texture(320, 240, 7);
  for (int allowed : {30, 0}) {
    TrackerOptions o;
    o.support_points = 0;
    o.out_of_view_frames = allowed;
    auto t = FeatureTracker::Create(o);
    ASSERT_TRUE(t);
    ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 200)));
    const Eigen::Vector2d p0 = t->initial_px();
    // Down 12 px a frame for 8 frames (out past the bottom edge), then back up.
    const auto dy = [](int k) { return 12.0 * (k <= 8 ? k : 16 - k); };
    bool lost = false, out_of_view_seen = false;
    TrackResult last;
    for (int k = 1; k <= 16; ++k) {
      cv::Mat frame = Shifted(image, 0, dy(k));
      TrackPrediction prediction;
      Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
      H(1, 2) = dy(k) - dy(k - 1);
      prediction.H_cur_from_prev = H;
      auto r = t->Update(frame, &prediction);
      ASSERT_TRUE(r) << r.error().message;
      lost = lost || r->state == TrackState::kLost;
      if (p0.y() + dy(k) > 250) out_of_view_seen = true;
      last = *r;
    }
    ASSERT_TRUE(out_of_view_seen);
    if (allowed > 0) {
      EXPECT_FALSE(lost);
      EXPECT_EQ(last.state, TrackState::kTracking);
      EXPECT_LT((last.pixel - p0).norm(), 0.5);
    } else {
      EXPECT_TRUE(lost);
    }
  }
}

// A feature predicted at the image's edge, its template partly outside, is not matched: a
// look-alike inside the search window there is no match (the campaign's slips: a site near the
// top edge as the vehicle pitched, matched 36 px from its prediction on another feature).
TEST(FeatureTracker, AFeatureWhoseTemplateLeavesTheImageIsNotMatchedOnALookAlike) {
  const cv::Mat image = Texture(320, 240, 9);
  TrackerOptions o;
  o.support_points = 0;
  auto t = FeatureTracker::Create(o);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 24)));
  const Eigen::Vector2d p0 = t->initial_px();
  const int half = o.template_side_px / 2;
  const double dy = 5 - p0.y();  // the feature's centre 5 px from the top
  cv::Mat frame = Shifted(image, 0, dy);
  const cv::Rect patch(static_cast<int>(p0.x()) - half, static_cast<int>(p0.y()) - half,
                       o.template_side_px, o.template_side_px);
  image(patch).copyTo(frame(patch + cv::Point(8, static_cast<int>(dy) + 20)));  // a look-alike
  TrackPrediction prediction;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(1, 2) = dy;
  prediction.H_cur_from_prev = H;
  auto r = t->Update(frame, &prediction);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->state, TrackState::kCoasting);
  EXPECT_LT((r->pixel - (p0 + Eigen::Vector2d(0, dy))).norm(), 1e-6);
}

// With the caller's prediction the search window is predicted_search_side_px: a look-alike
// 20 px from a good prediction, the feature itself hidden, is outside it and not matched (the
// campaign's slips: matches 25–40 px from the prediction, whose error is otherwise under 8 px);
// with the full window it is taken. Either way the visible feature is tracked within a pixel.
TEST(FeatureTracker, APredictedMotionKeepsTheMatchOffALookAlikeOutsideItsWindow) {
  const cv::Mat image = Texture(320, 240, 11);
  for (const int side : {0, 41}) {
    TrackerOptions o;
    o.support_points = 0;
    o.predicted_search_side_px = side;
    auto t = FeatureTracker::Create(o);
    ASSERT_TRUE(t);
    ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 120)));
    const Eigen::Vector2d p0 = t->initial_px(), shift(4, 3);
    TrackPrediction prediction;
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H(0, 2) = shift.x();
    H(1, 2) = shift.y();
    prediction.H_cur_from_prev = H;
    const int half = o.template_side_px / 2;
    const cv::Rect patch(static_cast<int>(p0.x()) - half, static_cast<int>(p0.y()) - half,
                         o.template_side_px, o.template_side_px);
    cv::Mat seen = Shifted(image, shift.x(), shift.y());
    auto r = t->Update(seen, &prediction);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->state, TrackState::kTracking) << side;
    EXPECT_LT((r->pixel - (p0 + shift)).norm(), 1.0) << side;

    cv::Mat hidden = Shifted(image, 2 * shift.x(), 2 * shift.y());
    const cv::Point at(static_cast<int>(2 * shift.x()), static_cast<int>(2 * shift.y()));
    hidden(patch + at).setTo(90);                                // the feature hidden
    image(patch).copyTo(hidden(patch + at + cv::Point(20, 0)));  // its look-alike 20 px off
    r = t->Update(hidden, &prediction);
    ASSERT_TRUE(r) << r.error().message;
    if (side == 0) {
      EXPECT_EQ(r->state, TrackState::kTracking);
      EXPECT_LT((r->pixel - (p0 + 2 * shift + Eigen::Vector2d(20, 0))).norm(), 1.0);
    } else {
      EXPECT_EQ(r->state, TrackState::kCoasting);
      EXPECT_LT((r->pixel - r->predicted_px).norm(), 1e-9);  // on the prediction
      EXPECT_LT((r->pixel - (p0 + 2 * shift)).norm(), 1.0);
    }
  }
}

TEST(FeatureTracker, ThePredictedSearchWindowIsValidated) {
  TrackerOptions o;
  o.predicted_search_side_px = 20;  // even
  EXPECT_FALSE(FeatureTracker::Create(o));
  o.predicted_search_side_px = 21;  // not larger than the template
  EXPECT_FALSE(FeatureTracker::Create(o));
  o.predicted_search_side_px = 41;
  EXPECT_TRUE(FeatureTracker::Create(o));
}

// A bright vertical edge on a faint grain that is new in every frame (nothing but the edge
// matches from frame to frame): the match fixes the feature across the edge, and along it
// NCC's peak is wherever the grain happens to correlate.
cv::Mat EdgeOnFreshGrain(double edge_x, unsigned grain_seed) {
  cv::Mat grain = Texture(160, 120, grain_seed), grey;
  grain.convertTo(grey, CV_32F, 0.03, 60);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)  // a 1 px ramp centred on edge_x: a sub-pixel edge
      grey.at<float>(y, x) += 120.0f * static_cast<float>(std::clamp(x - edge_x + 0.5, 0.0, 1.0));
  cv::Mat out;
  grey.convertTo(out, CV_8U);
  return out;
}

TEST(FeatureTracker, AMatchOnAnEdgeKeepsThePredictionAlongTheEdge) {
  const cv::Mat first = EdgeOnFreshGrain(80, 1), second = EdgeOnFreshGrain(82, 2);
  // The edge moved 2 px across (x); along it (y) the caller predicts 5 px, and predicts 1 px
  // across: the match must correct the one and keep the other.
  TrackPrediction prediction;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 2) = 1;
  H(1, 2) = 5;
  prediction.H_cur_from_prev = H;
  for (const double ratio : {0.0, 0.1}) {
    TrackerOptions o;
    o.support_points = 0;
    o.min_eigenvalue = 0;
    o.edge_eigen_ratio = ratio;
    auto t = FeatureTracker::Create(o);
    ASSERT_TRUE(t);
    ASSERT_TRUE(t->Initialize(first, Eigen::Vector2d(80, 60)));
    const Eigen::Vector2d p0 = t->initial_px();
    auto r = t->Update(second, &prediction);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->state, TrackState::kTracking) << ratio;
    EXPECT_NEAR(r->pixel.x(), p0.x() + 2, 0.3) << ratio;  // across: the match
    if (ratio == 0) {
      EXPECT_EQ(r->aperture_weight, 1);
      EXPECT_GT(std::abs(r->pixel.y() - (p0.y() + 5)), 1.0);  // along: the grain's chance peak
    } else {
      EXPECT_LT(r->aperture_weight, 0.1);
      EXPECT_NEAR(r->pixel.y(), p0.y() + 5, 0.5);  // along: the prediction's
    }
  }
  // On texture the weight is 1: the match is taken whole.
  const cv::Mat image = Texture(160, 120, 3);
  TrackerOptions o;
  o.edge_eigen_ratio = 0.1;
  auto t = FeatureTracker::Create(o);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(80, 60)));
  H(0, 2) = 2;
  H(1, 2) = 2;
  prediction.H_cur_from_prev = H;
  auto r = t->Update(Shifted(image, 3, 1), &prediction);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->aperture_weight, 1);
  EXPECT_LT((r->pixel - (t->initial_px() + Eigen::Vector2d(3, 1))).norm(), 0.1);
}

// R6: the feature alone occluded: the support points' consensus carries it within 1 px.
TEST(FeatureTracker, SupportPointsCarryTheFeatureThroughAnOcclusion) {
  const cv::Mat image = Texture(320, 240, 6);
  auto t = FeatureTracker::Create(TrackerOptions{});
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(image, Eigen::Vector2d(160, 120)));
  ASSERT_GE(t->last().supports_active, 4);
  const Eigen::Vector2d p0 = t->initial_px(), v(0.8, -0.5);
  for (int k = 1; k <= 25; ++k) {
    cv::Mat frame = Shifted(image, k * v.x(), k * v.y());
    const Eigen::Vector2d truth = p0 + k * v;
    const bool occluded = k >= 8 && k < 18;
    if (occluded)
      frame(cv::Rect(static_cast<int>(truth.x()) - 12, static_cast<int>(truth.y()) - 12, 25, 25))
          .setTo(60);
    auto r = t->Update(frame);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_LT((r->pixel - truth).norm(), 1.0) << "frame " << k;
    if (occluded) {
      EXPECT_EQ(r->state, TrackState::kCoasting) << k;
      EXPECT_GE(r->support_used, 3) << k;
    }
    if (k == 18) {
      EXPECT_EQ(r->state, TrackState::kReacquired);
    }
  }
}

// R7: after the first frame, Update allocates nothing (matching, warping, supports, a skipped
// frame included).
TEST(FeatureTracker, UpdateAllocatesNothingAfterTheFirstFrame) {
  const cv::Mat image = Texture(320, 240, 7);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 8; ++k)
    frames.push_back(Shifted(image, 1.5 * k, 0.5 * k));
  frames[5](cv::Rect(100, 60, 120, 120)).setTo(0);  // a frame with nothing to match
  auto t = FeatureTracker::Create(TrackerOptions{});
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->Initialize(frames[0], Eigen::Vector2d(160, 120)));
  TrackPrediction prediction;
  prediction.scale = 1.01;
  prediction.rotation_rad = 0.01;
  ASSERT_TRUE(t->Update(frames[1], &prediction));
  tools::StartCountingAllocations();
  long failures = 0;
  for (int k = 2; k < 8; ++k)
    failures += t->Update(frames[k], k % 2 ? &prediction : nullptr).has_value() ? 0 : 1;
  const long allocations = tools::StopCountingAllocations();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace palace::track
