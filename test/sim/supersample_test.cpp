// Supersampling anti-aliases geometric edges: a thin bright painted line on black ground,
// rendered through an undistorted camera (so the post-warp is an exact pixel copy) once with one
// sample per pixel and once with 2×2. One sample: every pixel is ground or paint, and a row's
// line width jumps by whole pixels. 2×2: edge pixels take partial-coverage grey levels and each
// row's integrated brightness follows the line's true width.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "palace/sim/cahvor_renderer.hpp"
#include "palace/sim/stereo_renderer.hpp"

namespace palace::sim {
namespace {

constexpr double kHeight_m = 10.0, kF_px = 500.0, kCx = 79.3, kCy = 59.5;
constexpr int kWidth = 160, kRows = 120;
// 4.7 cm of paint at 10 m: 2.35 px, slanted so that its edges cross the pixels at every phase.
constexpr double kLineWidth_m = 0.047;
const Eigen::Vector2d kFrom(2.0, -0.27), kTo(-2.0, 0.27);

World LineWorld() {
  World world;
  world.ground.size_m = Eigen::Vector2d(20, 20);
  world.ground.albedo = 0.0;  // black ground: the row's brightness is the paint's alone
  StripSpec line;
  line.from_ne_m = kFrom;
  line.to_ne_m = kTo;
  line.width_m = kLineWidth_m;
  line.albedo = 0.4;  // paint ≈ 190 DN: no clipping
  world.lines.push_back(line);
  return world;
}

// Looking straight down from 10 m: image x = east, image y = south.
camera::CahvorModel DownwardCamera() {
  RigidTransform T;
  T.R.col(0) = Eigen::Vector3d(0, 1, 0);
  T.R.col(1) = Eigen::Vector3d(-1, 0, 0);
  T.R.col(2) = Eigen::Vector3d(0, 0, 1);
  T.t = Eigen::Vector3d(0, 0, -kHeight_m);
  return camera::CahvorModel::FromIntrinsics({kF_px, kF_px, kCx, kCy, 0, 0, 0, 0, 0}, T,
                                             {kWidth, kRows});
}

struct LineStats {
  int paint = 0, partial = 0;   // pixels ≥ 85 % of the paint level; between 10 % and 85 %
  double mean_width_ratio = 0;  // mean over rows of (row sum / paint level) / true width
  double rms_width_error = 0;   // RMS over rows of that ratio − 1
  double mean_centre_px = 0;    // mean over rows of the brightness centroid − the true centre
};

LineStats Measure(const cv::Mat& grey) {
  // The paint level: the mean of the fully covered pixels (paint carries a ±6 % texture).
  double level_sum = 0;
  int level_n = 0;
  double peak = 0;
  cv::minMaxLoc(grey, nullptr, &peak);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      if (const double v = grey.at<unsigned char>(y, x); v > 0.85 * peak) {
        level_sum += v;
        ++level_n;
      }
  const double level = level_sum / std::max(level_n, 1);
  // The width a row of pixels crosses: perpendicular width / cos(slant).
  const Eigen::Vector2d d = kTo - kFrom;
  const double width_px = kLineWidth_m * kF_px / kHeight_m * d.norm() / std::abs(d.x());
  LineStats s;
  double sum = 0, sum2 = 0, centre = 0;
  int rows = 0;
  for (int y = 5; y < grey.rows - 5; ++y) {
    // The line's centre in this row (paint lies 2 mm above the ground).
    const double n = -(y - kCy) * kHeight_m / kF_px;
    const double e = kFrom.y() + (n - kFrom.x()) / d.x() * d.y();
    const double true_x = kCx + kF_px * e / (kHeight_m - 0.002);
    double row = 0, moment = 0;
    for (int x = 0; x < grey.cols; ++x) {
      const double v = grey.at<unsigned char>(y, x);
      row += v;
      moment += v * x;
      if (v >= 0.85 * level) {
        ++s.paint;
      } else if (v > 0.1 * level) {
        ++s.partial;
      }
    }
    const double ratio = row / level / width_px;
    sum += ratio;
    sum2 += (ratio - 1) * (ratio - 1);
    centre += moment / row - true_x;
    ++rows;
  }
  s.mean_centre_px = centre / rows;
  s.mean_width_ratio = sum / rows;
  s.rms_width_error = std::sqrt(sum2 / rows);
  return s;
}

TEST(Supersample, AntiAliasesAThinPaintedLine) {
  auto context = GlContext::Create();
  ASSERT_TRUE(context) << context.error().message;
  const World world = LineWorld();
  const camera::CahvorModel cam = DownwardCamera();
  LineStats stats[2];
  for (int s = 1; s <= 2; ++s) {
    auto renderer = CahvorRenderer::Create(context->get(), world, cam, s);
    ASSERT_TRUE(renderer) << renderer.error().message;
    EXPECT_EQ((*renderer)->supersample(), s);
    auto view = (*renderer)->Render(cam);
    ASSERT_TRUE(view) << view.error().message;
    ASSERT_EQ(view->grey_u8.size(), cv::Size(kWidth, kRows));
    stats[s - 1] = Measure(view->grey_u8);
    const LineStats& m = stats[s - 1];
    std::printf(
        "supersample %d: %d paint, %d partial px; row width %.3f of true, RMS error %.3f; "
        "centre %+.3f px\n",
        s, m.paint, m.partial, m.mean_width_ratio, m.rms_width_error, m.mean_centre_px);
    // Pixel centres are consistent at every factor: the line is where the camera model says.
    EXPECT_NEAR(m.mean_centre_px, 0.0, 0.05);
    // Truth stays exact and unblended: paint or ground, never in between.
    int line_ids = 0;
    for (int y = 0; y < kRows; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const int id = view->object_id.at<int>(y, x);
        EXPECT_TRUE(id == 0 || id == 1) << id;
        line_ids += id == 1 ? 1 : 0;
      }
    EXPECT_NEAR(line_ids, 2.35 * kRows, 0.05 * 2.35 * kRows);
  }
  // One sample per pixel: two levels only.
  EXPECT_EQ(stats[0].partial, 0);
  EXPECT_GT(stats[0].paint, 200);
  // 2×2: partial coverage along the edges (an edge whose crossing lies between a pixel's two
  // sub-sample columns: about one pixel per row), and each row's integrated brightness is the
  // line's width × contrast within a few percent, with a third of one sample's row-to-row error.
  EXPECT_GT(stats[1].partial, kRows / 2);
  EXPECT_NEAR(stats[1].mean_width_ratio, 1.0, 0.03);
  EXPECT_LT(stats[1].rms_width_error, 0.6 * stats[0].rms_width_error);
}

TEST(Supersample, RefusesFactorsOutsideOneToThree) {
  EXPECT_TRUE(ValidateSupersample(1));
  EXPECT_TRUE(ValidateSupersample(3));
  StereoRenderer::Options options;
  options.supersample = 4;
  auto renderer = StereoRenderer::Create(LineWorld(), DefaultStereoRig(), options);
  ASSERT_FALSE(renderer);
  EXPECT_EQ(renderer.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(renderer.error().message.find("supersample must be 1 to 3, got 4"), std::string::npos)
      << renderer.error().message;
  options.supersample = 0;
  EXPECT_FALSE(StereoRenderer::Create(LineWorld(), DefaultStereoRig(), options));
}

}  // namespace
}  // namespace palace::sim
