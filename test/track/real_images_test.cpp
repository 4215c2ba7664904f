// Tests on the shared real images (../shared/data/track, README there): named SharedData*.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/track_sequences.hpp"
#include "palace/track/feature_tracker.hpp"

namespace palace::track {
namespace {

namespace seq = sequences;

const cv::Mat& Aero1() {
  static const cv::Mat grey =
      cv::imread(PALACE_SHARED_DATA_DIR "/track/opencv_aero_pair/aero1.jpg", cv::IMREAD_GRAYSCALE);
  return grey;
}

// Requested pixels in the 320×240 frames (off-centre, so zoom and yaw move them).
// A 4× zoom about the centre (159.5, 119.5) keeps them in the frame.
const Eigen::Vector2d kRequests[] = {{185, 135}, {140, 105}, {175, 100}};

// R2: sub-pixel translations of a real image, exact truth: error < 0.1 px.
TEST(SharedDataTrack, SubPixelTranslationOfAero1) {
  const cv::Mat& base = Aero1();
  ASSERT_FALSE(base.empty());
  const Eigen::Vector2d shifts[] = {{0.25, 0},   {0, 0.5},     {0.5, 0.5},
                                    {-0.3, 0.7}, {1.75, -2.4}, {-4.6, 3.2}};
  double worst = 0, sum = 0;
  int n = 0;
  for (const Eigen::Vector2d& request :
       {Eigen::Vector2d(320, 240), Eigen::Vector2d(200, 150), Eigen::Vector2d(450, 300)}) {
    for (const Eigen::Vector2d& d : shifts) {
      TrackerOptions o;
      o.support_points = 0;
      auto t = FeatureTracker::Create(o);
      ASSERT_TRUE(t);
      ASSERT_TRUE(t->Initialize(base, request));
      cv::Mat shifted;
      cv::warpAffine(base, shifted, cv::Matx23d(1, 0, d.x(), 0, 1, d.y()), base.size(),
                     cv::INTER_CUBIC, cv::BORDER_REFLECT);
      auto r = t->Update(shifted);
      ASSERT_TRUE(r);
      const double e = (r->pixel - (t->initial_px() + d)).norm();
      worst = std::max(worst, e);
      sum += e;
      ++n;
    }
  }
  std::printf("sub-pixel translation of aero1: mean %.3f px, worst %.3f px over %d\n", sum / n,
              worst, n);
  EXPECT_LT(worst, 0.1);
}

// R3: a hover with jitter (shifts ±3 px, rotations ±2°, no prediction): the thesis's replace
// policy random-walks away; first and hybrid stay on the feature.
TEST(SharedDataTrack, HoverJitterReplaceDriftsHybridAndFirstDoNot) {
  ASSERT_FALSE(Aero1().empty());
  const seq::Sequence s = seq::HoverJitter(Aero1(), 300, 1);
  double final_error[3] = {0, 0, 0};
  for (const Eigen::Vector2d& request : kRequests) {
    for (TemplatePolicy p :
         {TemplatePolicy::kReplace, TemplatePolicy::kFirst, TemplatePolicy::kHybrid}) {
      TrackerOptions o;
      o.policy = p;
      const seq::RunStats st = seq::RunPalace(s, o, request, false);
      ASSERT_TRUE(st.error.empty()) << st.error;
      std::printf("hover %s from (%g, %g): mean %.2f final %.2f max %.2f px, refreshes %d\n",
                  ToString(p), request.x(), request.y(), st.mean_error_px, st.final_error_px,
                  st.max_error_px, st.refreshes);
      final_error[static_cast<int>(p)] += st.final_error_px / std::size(kRequests);
    }
  }
  const double replace = final_error[0], first = final_error[1], hybrid = final_error[2];
  EXPECT_LT(first, 0.5);
  EXPECT_LT(hybrid, 0.5);
  EXPECT_GT(replace, 1.0);
  EXPECT_GT(replace, 3 * std::max(first, hybrid));
}

// R5: a 4× zoom over 40 frames with the predicted scale: final error ≤ 1 px.
TEST(SharedDataTrack, FourTimesZoomWithPredictedScale) {
  ASSERT_FALSE(Aero1().empty());
  const seq::Sequence s = seq::Zoom(Aero1(), 40);
  for (const Eigen::Vector2d& request : kRequests) {
    const seq::RunStats st = seq::RunPalace(s, TrackerOptions{}, request, true);
    ASSERT_TRUE(st.error.empty()) << st.error;
    std::printf("zoom from (%g, %g): mean %.2f final %.2f px, refreshes %d, coasting %d\n",
                request.x(), request.y(), st.mean_error_px, st.final_error_px, st.refreshes,
                st.coasting);
    EXPECT_LE(st.final_error_px, 1.0);
  }
}

// R4, R5: a 30° yaw over 30 frames, the rotation given as R_cur_from_prev with K.
TEST(SharedDataTrack, ThirtyDegreeYawWithPredictedRotation) {
  ASSERT_FALSE(Aero1().empty());
  const seq::Sequence s = seq::Yaw(Aero1(), 31);
  for (const Eigen::Vector2d& request : kRequests) {
    const seq::RunStats st = seq::RunPalace(s, TrackerOptions{}, request, true);
    ASSERT_TRUE(st.error.empty()) << st.error;
    std::printf("yaw from (%g, %g): mean %.2f final %.2f px, refreshes %d\n", request.x(),
                request.y(), st.mean_error_px, st.final_error_px, st.refreshes);
    EXPECT_LE(st.final_error_px, 1.0);
  }
}

// R5: graffiti 1 → 3 (a ≈ 40° change of viewpoint), OpenCV's homography as the prediction;
// the template warped by the homography's local affine at each point.
TEST(SharedDataTrackGraffiti, PointsFollowTheHomography) {
  const std::string dir = PALACE_SHARED_DATA_DIR "/track/opencv_graf_homography_GT/";
  const cv::Mat g1 = cv::imread(dir + "graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat g3 = cv::imread(dir + "graf3.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(g1.empty());
  ASSERT_FALSE(g3.empty());
  cv::FileStorage fs(dir + "H1to3p.xml", cv::FileStorage::READ);
  cv::Mat h;
  fs["H13"] >> h;
  ASSERT_EQ(h.rows, 3);
  Eigen::Matrix3d H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      H(i, j) = h.at<double>(i, j);
  TrackPrediction prediction;
  prediction.H_cur_from_prev = H;
  int tried = 0, within_1 = 0;
  double sum = 0;
  for (int y = 100; y <= 540; y += 110) {
    for (int x = 150; x <= 650; x += 125) {
      auto t = FeatureTracker::Create(TrackerOptions{});
      ASSERT_TRUE(t);
      if (!t->Initialize(g1, Eigen::Vector2d(x, y))) continue;
      const Eigen::Vector2d truth = (H * t->initial_px().homogeneous()).hnormalized();
      if (truth.x() < 40 || truth.y() < 40 || truth.x() > g3.cols - 41 || truth.y() > g3.rows - 41)
        continue;
      auto r = t->Update(g3, &prediction);
      ASSERT_TRUE(r);
      const double e = (r->pixel - truth).norm();
      ++tried;
      within_1 += e <= 1 ? 1 : 0;
      sum += std::min(e, 10.0);
    }
  }
  std::printf("graffiti 1->3: %d points, %d within 1 px, mean (errors capped at 10) %.2f px\n",
              tried, within_1, sum / tried);
  ASSERT_GE(tried, 15);
  EXPECT_GE(within_1, 0.8 * tried);
}

}  // namespace
}  // namespace palace::track
