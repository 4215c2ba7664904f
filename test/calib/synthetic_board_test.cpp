#include "palace/calib/synthetic_board.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/calib/board.hpp"
#include "palace/calib/board_detector.hpp"

namespace palace::calib {
namespace {

// Unprojecting every sub-sample is the expensive part, so the suite shares one renderer per
// camera of the default rig.
const SyntheticRig& Rig() {
  static const SyntheticRig rig = DefaultSyntheticRig();
  return rig;
}

const BoardRenderer& LeftRenderer() {
  static const BoardRenderer renderer = BoardRenderer::Create(Rig().left, 3).value();
  return renderer;
}

const BoardRenderer& RightRenderer() {
  static const BoardRenderer renderer = BoardRenderer::Create(Rig().right, 3).value();
  return renderer;
}

BoardSpec DefaultDots() {
  return *ParseBoardSpec("dots:10x7:0.04");
}

double Pixel(const cv::Mat& image, const Eigen::Vector2d& q) {
  return image.at<std::uint8_t>(static_cast<int>(std::lround(q.y())),
                                static_cast<int>(std::lround(q.x())));
}

// A fronto-parallel pose of the board in the left camera frame at the given distance, with
// feature `feature` on the ray through pixel q.
RigidTransform FrontoParallel(const BoardSpec& spec, int feature, const Eigen::Vector2d& q,
                              double distance_m) {
  camera::Ray ray;
  EXPECT_TRUE(Rig().left.Unproject(q, &ray));
  const Eigen::Vector3d target = ray.direction * (distance_m / ray.direction.z());
  RigidTransform T;
  T.t = target - BoardPoints(spec)[static_cast<std::size_t>(feature)];
  return T;
}

// -------------------------------------------------------------------------------------------
// The rig

TEST(SyntheticRig, DefaultRigIsAPlausibleStereoPair) {
  const SyntheticRig& rig = Rig();
  ASSERT_TRUE(rig.left.Validate());
  ASSERT_TRUE(rig.right.Validate());
  EXPECT_EQ(rig.left.size(), (camera::ImageSize{640, 480}));
  EXPECT_EQ(rig.right.size(), (camera::ImageSize{640, 480}));
  EXPECT_LT(rig.left.C().norm(), 1e-15);  // the rig frame is the left camera's frame
  EXPECT_NEAR((rig.right.C() - rig.left.C()).norm(), 0.30, 1e-12);
  EXPECT_NEAR(rig.right.C().x(), 0.30, 1e-12);

  const auto left = rig.left.ToIntrinsics();
  const auto right = rig.right.ToIntrinsics();
  ASSERT_TRUE(left);
  ASSERT_TRUE(right);
  EXPECT_NEAR(left->first.fx_px, 520.0, 1e-9);
  EXPECT_NEAR(left->first.fy_px, 519.0, 1e-9);
  EXPECT_NEAR(left->first.r1, -0.10, 1e-12);
  EXPECT_NEAR(left->first.r2, 0.02, 1e-12);
  EXPECT_NE(left->first.fx_px, right->first.fx_px);
  EXPECT_TRUE(left->second.R.isIdentity(1e-12));  // the left camera's axes are the rig's
  const double turn_deg = RadToDeg(Eigen::AngleAxisd(right->second.R).angle());
  EXPECT_GT(turn_deg, 0.4);
  EXPECT_LT(turn_deg, 1.0);
}

// -------------------------------------------------------------------------------------------
// Rendering

TEST(SyntheticBoardRender, DotsAreDarkAtTheirCentresAndTheBoardIsBrightBetween) {
  const BoardSpec spec = DefaultDots();
  const std::vector<RigidTransform> poses = GenerateBoardPoses(Rig(), spec, 9, 7);
  ASSERT_EQ(poses.size(), 9u);
  const BoardRenderOptions options;
  const double mid_level = 0.5 * (options.board_dn + options.dot_dn);
  for (const BoardRenderer* renderer : {&LeftRenderer(), &RightRenderer()}) {
    for (const RigidTransform& T : poses) {
      const Expected<cv::Mat> image = renderer->Render(T, spec, options);
      ASSERT_TRUE(image) << image.error().message;
      ASSERT_EQ(image->type(), CV_8UC1);
      ASSERT_EQ(image->cols, 640);
      ASSERT_EQ(image->rows, 480);
      const std::vector<Eigen::Vector2d> centres = ProjectBoardFeatures(renderer->model(), T, spec);
      for (const Eigen::Vector2d& q : centres)
        EXPECT_LT(Pixel(*image, q), mid_level);
      // Halfway between neighbours along a row and down a column: white board.
      for (int row = 0; row < spec.rows; ++row) {
        for (int col = 0; col < spec.cols; ++col) {
          const Eigen::Vector3d p(col * spec.spacing_m, row * spec.spacing_m, 0.0);
          for (const Eigen::Vector3d& step : {Eigen::Vector3d(0.5 * spec.spacing_m, 0, 0),
                                              Eigen::Vector3d(0, 0.5 * spec.spacing_m, 0)}) {
            Eigen::Vector2d q;
            ASSERT_TRUE(renderer->model().Project(T * (p + step), &q));
            EXPECT_GT(Pixel(*image, q), mid_level);
          }
        }
      }
    }
  }
}

TEST(SyntheticBoardRender, DotCentroidIsTheProjectedCentreForAFrontoParallelBoard) {
  const BoardSpec spec = DefaultDots();
  const BoardRenderOptions options;
  // Feature 34 (row 3, col 4) a fraction of a pixel off the principal point, 0.6 m away:
  // dots of about 14 px diameter, 35 px apart.
  const int feature = 3 * spec.cols + 4;
  const RigidTransform T = FrontoParallel(spec, feature, {322.5 + 0.37, 236.5 - 0.21}, 0.6);
  const Expected<cv::Mat> image = LeftRenderer().Render(T, spec, options);
  ASSERT_TRUE(image) << image.error().message;
  const std::vector<Eigen::Vector2d> truth = ProjectBoardFeatures(Rig().left, T, spec);

  // The dots next to the image centre, where the distortion barely changes over a dot.
  for (const int f : {feature, feature + 1, feature + spec.cols, feature + spec.cols + 1}) {
    const Eigen::Vector2d& q = truth[static_cast<std::size_t>(f)];
    // Area-weighted darkness (board level minus image) over a window that holds one whole dot,
    // blur included, and none of its neighbours.
    constexpr int kHalf = 12;
    const int cx = static_cast<int>(std::lround(q.x()));
    const int cy = static_cast<int>(std::lround(q.y()));
    double sum = 0, sum_x = 0, sum_y = 0;
    for (int y = cy - kHalf; y <= cy + kHalf; ++y) {
      for (int x = cx - kHalf; x <= cx + kHalf; ++x) {
        const double w = options.board_dn - image->at<std::uint8_t>(y, x);
        sum += w;
        sum_x += w * x;
        sum_y += w * y;
      }
    }
    const Eigen::Vector2d centroid(sum_x / sum, sum_y / sum);
    EXPECT_LT((centroid - q).norm(), 0.05)
        << "feature " << f << ": centroid " << centroid.transpose() << ", truth " << q.transpose();
  }
}

TEST(SyntheticBoardRender, SameSeedGivesTheSameImageAnotherSeedOtherNoise) {
  const BoardSpec spec = DefaultDots();
  const RigidTransform T = GenerateBoardPoses(Rig(), spec, 1, 3).at(0);
  BoardRenderOptions options;
  options.seed = 11;
  const cv::Mat a = *LeftRenderer().Render(T, spec, options);
  const cv::Mat b = *LeftRenderer().Render(T, spec, options);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  // A renderer of its own (and the one-shot function) gives the same image too.
  const cv::Mat c = RenderBoardImage(Rig().left, T, spec, options);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(cv::countNonZero(a != c), 0);

  options.seed = 12;
  const cv::Mat d = *LeftRenderer().Render(T, spec, options);
  cv::Mat difference;
  cv::absdiff(a, d, difference);
  const double changed = cv::countNonZero(difference) / static_cast<double>(difference.total());
  EXPECT_GT(changed, 0.5);  // 2 DN noise changes most rounded pixels
  double max_difference = 0;
  cv::minMaxLoc(difference, nullptr, &max_difference);
  EXPECT_LT(max_difference, 25.0);  // only the noise differs: at most about 6 σ of 2√2 DN
  EXPECT_NEAR(cv::mean(difference)[0], 2.0 * std::sqrt(2.0) * std::sqrt(2.0 / kPi), 0.3);
}

TEST(SyntheticBoardRender, NoiseFreeImageIsExactAwayFromEdges) {
  const BoardSpec spec = DefaultDots();
  BoardRenderOptions options;
  options.noise_sigma_dn = 0.0;
  options.blur_sigma_px = 0.0;
  options.background_texture_dn = 0.0;
  const RigidTransform T = FrontoParallel(spec, 0, {200.0, 150.0}, 0.7);
  const cv::Mat image = *LeftRenderer().Render(T, spec, options);
  const std::vector<Eigen::Vector2d> centres = ProjectBoardFeatures(Rig().left, T, spec);
  for (const Eigen::Vector2d& q : centres)
    EXPECT_EQ(Pixel(image, q), options.dot_dn);
  EXPECT_EQ(image.at<std::uint8_t>(5, 5), options.background_dn);
  EXPECT_EQ(image.at<std::uint8_t>(470, 630), options.background_dn);
  // Inside the margin: half a spacing outside feature 0, diagonally.
  Eigen::Vector2d q;
  ASSERT_TRUE(Rig().left.Project(
      T * Eigen::Vector3d(-0.5 * spec.spacing_m, -0.5 * spec.spacing_m, 0.0), &q));
  EXPECT_EQ(Pixel(image, q), options.board_dn);
  // Beyond the margin (1 spacing): background.
  ASSERT_TRUE(Rig().left.Project(T * Eigen::Vector3d(-1.3 * spec.spacing_m, 0.0, 0.0), &q));
  EXPECT_EQ(Pixel(image, q), options.background_dn);
}

TEST(SyntheticBoardRender, ChessboardSquaresAlternateWithTheOuterCornerSquareDark) {
  const BoardSpec spec = *ParseBoardSpec("chess:9x6:0.04");
  BoardRenderOptions options;
  options.noise_sigma_dn = 0.0;
  const RigidTransform T = FrontoParallel(spec, 0, {180.0, 130.0}, 0.9);
  const cv::Mat image = *LeftRenderer().Render(T, spec, options);
  const double s = spec.spacing_m;
  const auto level_at = [&](double x, double y) {
    Eigen::Vector2d q;
    EXPECT_TRUE(Rig().left.Project(T * Eigen::Vector3d(x, y, 0.0), &q));
    return Pixel(image, q);
  };
  // Square (i, j) covers [i s, (i + 1) s] × [j s, (j + 1) s], i = -1 … cols - 1; (-1, -1) is
  // dark, as on OpenCV's pattern.
  for (int j = -1; j <= spec.rows - 1; ++j) {
    for (int i = -1; i <= spec.cols - 1; ++i) {
      const double level = level_at((i + 0.5) * s, (j + 0.5) * s);
      if ((i + j) % 2 == 0) {
        EXPECT_LT(level, 40.0) << i << "," << j;
      } else {
        EXPECT_GT(level, 215.0) << i << "," << j;
      }
    }
  }
  // The white margin beyond the squares, then background.
  EXPECT_GT(level_at(-1.5 * s, 2.5 * s), 215.0);
  EXPECT_GT(level_at(spec.cols * s + 0.5 * s, 0.5 * s), 215.0);
  EXPECT_LT(level_at(-2.3 * s, 2.5 * s), 140.0);
}

TEST(SyntheticBoardRender, RejectsWhatItCannotRender) {
  camera::CahvorModel no_size = Rig().left;
  no_size.set_size({});
  EXPECT_EQ(BoardRenderer::Create(no_size).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(BoardRenderer::Create(Rig().left, 0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(BoardRenderer::Create(Rig().left, 17).error().code, ErrorCode::kInvalidArgument);

  const BoardSpec spec = DefaultDots();
  const RigidTransform T = FrontoParallel(spec, 0, {200.0, 150.0}, 0.7);
  BoardRenderOptions options;
  options.supersample = 2;
  EXPECT_EQ(LeftRenderer().Render(T, spec, options).error().code, ErrorCode::kInvalidArgument);
  options = {};
  options.noise_sigma_dn = -1.0;
  EXPECT_FALSE(LeftRenderer().Render(T, spec, options));
  BoardSpec bad = spec;
  bad.spacing_m = 0.0;
  EXPECT_FALSE(LeftRenderer().Render(T, bad, {}));
  EXPECT_TRUE(RenderBoardImage(no_size, T, spec, {}).empty());
}

// -------------------------------------------------------------------------------------------
// Poses

TEST(SyntheticBoardPoses, KeepTheWholeBoardInsideBothImagesAndCoverEveryQuadrant) {
  const BoardSpec spec = DefaultDots();
  const std::vector<RigidTransform> poses = GenerateBoardPoses(Rig(), spec, 20, 1);
  ASSERT_EQ(poses.size(), 20u);

  bool quadrants[2][2][2] = {};  // camera, right half, bottom half
  double min_distance = 1e9, max_distance = 0, max_tilt_deg = 0;
  for (const RigidTransform& T : poses) {
    EXPECT_TRUE(BoardFitsBothImages(Rig(), spec, T));
    for (int camera = 0; camera < 2; ++camera) {
      const camera::CahvorModel& model = camera == 0 ? Rig().left : Rig().right;
      const std::vector<Eigen::Vector2d> q = ProjectBoardFeatures(model, T, spec);
      for (const Eigen::Vector2d& p : q) {
        EXPECT_GE(p.x(), 8.0);
        EXPECT_LE(p.x(), 631.0);
        EXPECT_GE(p.y(), 8.0);
        EXPECT_LE(p.y(), 471.0);
        quadrants[camera][p.x() >= 320.0][p.y() >= 240.0] = true;
      }
      // Feature 0 at the top left: rows run along +x, columns along +y.
      const Eigen::Vector2d& first = q.front();
      EXPECT_LT(first.x(), q[static_cast<std::size_t>(spec.cols - 1)].x());
      EXPECT_LT(first.y(), q[static_cast<std::size_t>((spec.rows - 1) * spec.cols)].y());
      EXPECT_LT(first.x() + first.y(), q.back().x() + q.back().y());
    }
    const Eigen::Vector3d centre = T * Eigen::Vector3d(0.18, 0.12, 0.0);
    min_distance = std::min(min_distance, centre.z());
    max_distance = std::max(max_distance, centre.z());
    max_tilt_deg = std::max(max_tilt_deg, RadToDeg(std::acos(T.R(2, 2))));
    EXPECT_LE(RadToDeg(std::acos(T.R(2, 2))), 50.0 + 1e-9);
    EXPECT_GE(RadToDeg(std::acos(T.R(2, 2))), 20.0 - 1e-9);
  }
  for (int camera = 0; camera < 2; ++camera) {
    for (int right = 0; right < 2; ++right) {
      for (int bottom = 0; bottom < 2; ++bottom) {
        EXPECT_TRUE(quadrants[camera][right][bottom])
            << "camera " << camera << " right " << right << " bottom " << bottom;
      }
    }
  }
  // Varied distance and tilt.
  EXPECT_GT(max_distance / min_distance, 1.5);
  EXPECT_GT(max_tilt_deg, 25.0);
}

TEST(SyntheticBoardPoses, AreDeterministicAndDependOnTheSeed) {
  const BoardSpec spec = DefaultDots();
  const std::vector<RigidTransform> a = GenerateBoardPoses(Rig(), spec, 10, 5);
  const std::vector<RigidTransform> b = GenerateBoardPoses(Rig(), spec, 10, 5);
  const std::vector<RigidTransform> c = GenerateBoardPoses(Rig(), spec, 10, 6);
  ASSERT_EQ(a.size(), 10u);
  ASSERT_EQ(b.size(), 10u);
  ASSERT_EQ(c.size(), 10u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].R, b[k].R);
    EXPECT_EQ(a[k].t, b[k].t);
    EXPECT_GT((a[k].t - c[k].t).norm(), 1e-6);
  }
}

TEST(SyntheticBoardPoses, ReturnNoneForABoardThatCannotFit) {
  // Ten times taller than wide: at a quarter of the image width (the smallest board the
  // generator uses) it is far taller than the image.
  const BoardSpec tall = *ParseBoardSpec("dots:2x30:0.04");
  EXPECT_TRUE(GenerateBoardPoses(Rig(), tall, 3, 1).empty());
  EXPECT_TRUE(GenerateBoardPoses(Rig(), DefaultDots(), 0, 1).empty());
}

// -------------------------------------------------------------------------------------------
// The detector on rendered views: the data is usable for the calibration it is made for.

TEST(SyntheticBoardDetection, DetectorFindsEveryRenderedViewNearTheTruth) {
  for (const char* text : {"dots:10x7:0.04", "chess:9x6:0.04"}) {
    const BoardSpec spec = *ParseBoardSpec(text);
    const std::vector<RigidTransform> poses = GenerateBoardPoses(Rig(), spec, 9, 2);
    ASSERT_EQ(poses.size(), 9u);
    double worst = 0, sum2 = 0;
    int n = 0;
    std::uint32_t seed = 0;
    for (const RigidTransform& T : poses) {
      for (const BoardRenderer* renderer : {&LeftRenderer(), &RightRenderer()}) {
        BoardRenderOptions options;
        options.seed = ++seed;
        const cv::Mat image = *renderer->Render(T, spec, options);
        const Expected<BoardDetection> found = DetectBoard(image, spec);
        ASSERT_TRUE(found) << text << ": " << found.error().message;
        const std::vector<Eigen::Vector2d> truth = ProjectBoardFeatures(renderer->model(), T, spec);
        ASSERT_EQ(found->points_px.size(), truth.size());
        for (std::size_t k = 0; k < truth.size(); ++k) {
          const double e = (found->points_px[k] - truth[k]).norm();
          worst = std::max(worst, e);
          sum2 += e * e;
          ++n;
        }
      }
    }
    std::cout << text << ": detection error rms " << std::sqrt(sum2 / n) << " px, max " << worst
              << " px\n";
    // Dot centroids carry the perspective bias (up to a few tenths of a pixel for these
    // tilts), which the calibration removes; the order must be right everywhere.
    EXPECT_LT(worst, 0.5) << text;
  }
}

}  // namespace
}  // namespace palace::calib
