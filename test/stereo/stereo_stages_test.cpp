// The stages of thesis §2.1.2 one by one: pyramid, prefilter, rectification, range map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "palace/sim/stereo_rig.hpp"
#include "palace/stereo/prefilter.hpp"
#include "palace/stereo/pyramid.hpp"
#include "palace/stereo/range_map.hpp"
#include "palace/stereo/rectification.hpp"

namespace palace::stereo {
namespace {

TEST(Pyramid, ModelFollowsThePixels) {
  const auto rig = sim::DefaultStereoRig();
  const Eigen::Vector3d p(0.7, -0.4, 9.0);
  Eigen::Vector2d q0, q1, q2;
  ASSERT_TRUE(rig.left.Project(p, &q0));
  ASSERT_TRUE(ModelAtLevel(rig.left, 1).Project(p, &q1));
  ASSERT_TRUE(ModelAtLevel(rig.left, 2).Project(p, &q2));
  // Level-1 pixel x' covers 2x' and 2x' + 1: x = 2x' + 1/2.
  EXPECT_NEAR((q0 - (2.0 * q1 + Eigen::Vector2d(0.5, 0.5))).norm(), 0, 1e-9);
  EXPECT_NEAR((q1 - (2.0 * q2 + Eigen::Vector2d(0.5, 0.5))).norm(), 0, 1e-9);
  EXPECT_EQ(ModelAtLevel(rig.left, 2).size().width_px, 160);
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(7));
  auto reduced = PyramidReduce(image, 2);
  ASSERT_TRUE(reduced);
  EXPECT_EQ(reduced->cols, 160);
  EXPECT_EQ(reduced->rows, 120);
  EXPECT_FALSE(PyramidReduce(image, 3));
  EXPECT_FALSE(PyramidReduce(cv::Mat(), 1));
}

TEST(Prefilter, RemovesBrightnessKeepsTexture) {
  cv::Mat flat(64, 64, CV_8UC1, cv::Scalar(90));
  for (auto kind : {PrefilterKind::kLaplacianOfGaussian, PrefilterKind::kBilateral}) {
    PrefilterOptions o;
    o.kind = kind;
    cv::Mat out;
    ASSERT_TRUE(Prefilter(flat, o, &out));
    EXPECT_EQ(cv::norm(out, cv::Mat(64, 64, CV_8UC1, cv::Scalar(128)), cv::NORM_INF), 0);
    // A brightness offset between the cameras disappears.
    cv::Mat texture(64, 64, CV_8UC1);
    cv::randu(texture, 40, 160);
    cv::Mat a, b;
    ASSERT_TRUE(Prefilter(texture, o, &a));
    ASSERT_TRUE(Prefilter(texture + 30, o, &b));
    EXPECT_LE(cv::norm(a(cv::Rect(8, 8, 48, 48)), b(cv::Rect(8, 8, 48, 48)), cv::NORM_INF), 1);
    cv::Scalar mean, sigma;
    cv::meanStdDev(a, mean, sigma);
    EXPECT_GT(sigma[0], 5);
    EXPECT_LE(cv::norm(a - 128, cv::NORM_INF), o.cap);
  }
  PrefilterOptions bad;
  bad.cap = 0;
  cv::Mat out;
  EXPECT_FALSE(Prefilter(flat, bad, &out));
  EXPECT_FALSE(Prefilter(cv::Mat(4, 4, CV_32FC1), PrefilterOptions{}, &out));
}

TEST(Rectification, RowsAlignAndDisparityGivesDepth) {
  const auto rig = sim::DefaultStereoRig();  // distorted, right camera 0.2° off parallel
  auto rect = Rectify(rig.left, rig.right);
  ASSERT_TRUE(rect) << rect.error().message;
  EXPECT_NEAR(rect->baseline_m, 1.0, 1e-12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const double z = 5 + 25 * (0.5 + 0.5 * u(rng));
    const double y = u(rng), x = u(rng);  // in this order on every CPU (not one call's)
    const Eigen::Vector3d p_rect(x * 0.5 * z, y * 0.4 * z, z);
    // Through the rectified frame's axes: R_frame_from_rect columns are H, V, A directions.
    const Eigen::Vector3d A = rect->left.A();
    const Eigen::Vector3d X = (rect->left.H() - rect->left.H().dot(A) * A).normalized();
    const Eigen::Vector3d Y = A.cross(X);
    const Eigen::Vector3d p = rect->left.C() + p_rect.x() * X + p_rect.y() * Y + z * A;
    Eigen::Vector2d ql, qr;
    ASSERT_TRUE(rect->left.Project(p, &ql));
    ASSERT_TRUE(rect->right.Project(p, &qr));
    EXPECT_NEAR(ql.y(), qr.y(), 1e-9);
    EXPECT_NEAR(ql.x() - qr.x(), rect->focal_px * rect->baseline_m / z, 1e-9);
  }
  // The tables send each rectified pixel to the original pixel seeing the same ray.
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{10, 12}, {320, 240}, {600, 450}}) {
    camera::Ray ray;
    ASSERT_TRUE(rect->left.Unproject(Eigen::Vector2d(x, y), &ray));
    Eigen::Vector2d q;
    ASSERT_TRUE(rig.left.Project(ray.origin + 10 * ray.direction, &q));
    EXPECT_NEAR(rect->left_map_x.at<float>(y, x), q.x(), 1e-3);
    EXPECT_NEAR(rect->left_map_y.at<float>(y, x), q.y(), 1e-3);
  }
}

TEST(Rectification, RefusesPairsThatAreNotSideBySide) {
  const auto rig = sim::DefaultStereoRig();
  RigidTransform below;
  below.t = Eigen::Vector3d(0, 1, 0);
  auto stacked = Rectify(rig.left, sim::TransformModel(rig.left, below));
  ASSERT_FALSE(stacked);
  EXPECT_NE(stacked.error().message.find("not beside"), std::string::npos);
  auto same = Rectify(rig.left, rig.left);
  ASSERT_FALSE(same);
  EXPECT_NE(same.error().message.find("baseline"), std::string::npos);
  camera::CahvorModel small = rig.right;
  small.set_size({320, 240});
  EXPECT_FALSE(Rectify(rig.left, small));
}

TEST(RangeMap, DisparityBecomesPointsAlongTheRays) {
  const auto rig = sim::DefaultStereoRig();
  auto rect = Rectify(rig.left, rig.right);
  ASSERT_TRUE(rect);
  cv::Mat disparity(480, 640, CV_32FC1, cv::Scalar(26.0f));  // z = 520 · 1 / 26 = 20 m
  disparity.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();
  disparity.at<float>(6, 6) = 0.0f;
  RangeMap map;
  ASSERT_TRUE(RangeFromDisparity(disparity, rect->left, rect->baseline_m, &map));
  const double z = rect->focal_px * rect->baseline_m / 26.0;
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {320, 240}, {639, 479}}) {
    const cv::Vec3f p = map.point_m.at<cv::Vec3f>(y, x);
    const Eigen::Vector3d P(p[0], p[1], p[2]);
    EXPECT_NEAR((P - rect->left.C()).dot(rect->left.A()), z, 1e-4);
    EXPECT_NEAR((P - rect->left.C()).norm(), static_cast<double>(map.range_m.at<float>(y, x)),
                1e-4);
    Eigen::Vector2d q;
    ASSERT_TRUE(rect->left.Project(P, &q));
    EXPECT_NEAR((q - Eigen::Vector2d(x, y)).norm(), 0, 1e-3);
  }
  EXPECT_TRUE(std::isnan(map.range_m.at<float>(5, 5)));
  EXPECT_TRUE(std::isnan(map.range_m.at<float>(6, 6)));
  EXPECT_TRUE(std::isnan(map.point_m.at<cv::Vec3f>(6, 6)[2]));
  // σ_z = z² σ_d / (f b): 0.2 px at 20 m with f 520, b 1 m.
  EXPECT_NEAR(RangeSigma_m(20, 520, 1, 0.2), 400 * 0.2 / 520, 1e-12);
  const std::string ply =
      (std::filesystem::temp_directory_path() / "palace_range_test.ply").string();
  ASSERT_TRUE(WritePly(ply, map.point_m));
  std::ifstream in(ply, std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(header.find("element vertex " + std::to_string(640 * 480 - 2)), std::string::npos);
  std::filesystem::remove(ply);
  EXPECT_FALSE(RangeFromDisparity(cv::Mat(10, 10, CV_32FC1), rect->left, 1.0, &map));
  // Every pixel, disparities 1–95 px, against the model's own normalised rays.
  cv::theRNG().state = 3;
  cv::randu(disparity, 1.0f, 95.0f);
  ASSERT_TRUE(RangeFromDisparity(disparity, rect->left, rect->baseline_m, &map));
  double worst = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      camera::Ray ray;
      ASSERT_TRUE(rect->left.Unproject(Eigen::Vector2d(x, y), &ray));
      const double depth =
          rect->focal_px * rect->baseline_m / static_cast<double>(disparity.at<float>(y, x));
      const double range = depth / ray.direction.dot(rect->left.A());
      const cv::Vec3f p = map.point_m.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d P = ray.origin + range * ray.direction;
      worst = std::max(worst, (Eigen::Vector3d(p[0], p[1], p[2]) - P).norm() / range);
      worst = std::max(worst,
                       std::abs(static_cast<double>(map.range_m.at<float>(y, x)) - range) / range);
    }
  EXPECT_LT(worst, 1e-6);  // float rounding
}

// Hover frames averaged pixel by pixel: a pixel any frame missed is a hole, so every value is the
// mean of all the frames; frames that do not fit are refused by number.
TEST(RangeMap, AveragesFramesWhereEveryFrameRanged) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<cv::Mat> frames(3);
  for (int k = 0; k < 3; ++k)
    frames[k] = cv::Mat(4, 5, CV_32FC1, cv::Scalar(10.0 + k));
  frames[1].at<float>(2, 3) = nan;
  cv::Mat mean;
  ASSERT_TRUE(AverageRanges(frames, &mean));
  EXPECT_FLOAT_EQ(mean.at<float>(0, 0), 11.0f);
  EXPECT_TRUE(std::isnan(mean.at<float>(2, 3)));
  EXPECT_EQ(cv::countNonZero(mean == mean), 4 * 5 - 1);  // NaN != NaN: one hole
  frames.push_back(cv::Mat(4, 6, CV_32FC1, cv::Scalar(1)));
  const Status wrong = AverageRanges(frames, &mean);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("frame 4"), std::string::npos) << wrong.error().message;
  EXPECT_FALSE(AverageRanges({}, &mean));
}

}  // namespace
}  // namespace palace::stereo
