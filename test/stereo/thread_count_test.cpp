// A result must not depend on the thread count (flight logs are replayed and compared
// across machines with other core counts). The whole pipeline on 1, 2, 3 and 7 threads, every
// matcher configuration, the bilateral prefilter: bit-identical disparities (NaN holes included),
// range maps and refinement statistics. (The GL-rendered bundled scene: test/regression_sim.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "bench/middlebury.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/stereo/disparity_pipeline.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace palace::stereo {
namespace {

constexpr int kThreadCounts[] = {1, 2, 3, 7};

struct Config {
  std::string name;
  StereoOptions options;
};

std::vector<Config> Configs() {
  std::vector<Config> c(7);
  c[0].name = "semi-global census, 5 paths";
  c[1].name = "semi-global census, 3 paths";
  c[1].options.match.paths = 3;
  c[2].name = "semi-global SAD, 5 paths";
  c[2].options.match.cost = MatchCost::kSad;
  c[3].name = "semi-global SAD, 3 paths, no refinement";
  c[3].options.match.cost = MatchCost::kSad;
  c[3].options.match.paths = 3;
  c[3].options.refine.window_px = 0;
  c[4].name = "block census";
  c[4].options.match.mode = MatchMode::kBlock;
  c[5].name = "block SAD, window 9";
  c[5].options.match.mode = MatchMode::kBlock;
  c[5].options.match.cost = MatchCost::kSad;
  c[5].options.match.window_px = 9;
  c[5].options.match.texture_threshold = 4;
  c[6].name = "bilateral prefilter, semi-global SAD";
  c[6].options.prefilter.kind = PrefilterKind::kBilateral;
  c[6].options.match.cost = MatchCost::kSad;
  return c;
}

StereoOptions WithThreads(StereoOptions o, int threads) {
  o.match.threads = o.refine.threads = o.prefilter.threads = threads;
  return o;
}

// Bit for bit, so NaN holes must be holes at the same pixels (any other comparison of floats
// would let NaN ≠ NaN or −0 = 0 through). The first differing pixel, or −1.
long FirstDifference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 0;
  const auto row_bytes = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0)
      for (int x = 0; x < a.cols; ++x)
        if (std::memcmp(a.ptr(y, x), b.ptr(y, x), a.elemSize()) != 0)
          return static_cast<long>(y) * a.cols + x;
  return -1;
}

int Differences(const cv::Mat& a, const cv::Mat& b) {
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      n += std::memcmp(a.ptr(y, x), b.ptr(y, x), a.elemSize()) != 0;
  return n;
}

// A scene seen through the default rig's two CAHVOR models (as the other pipeline tests see
// theirs, without GL: this suite counts heap allocations, which Mesa's LLVM does not survive
// under ASan): ground sloping away from the rig, 7–14 m, with a box 8.5 m off, 1 cm texels.
// Disparities 37–75 px that change down the image, so the semi-global paths from above matter.
struct Rendered {
  sim::StereoRig rig;
  cv::Mat left, right;
};
cv::Mat View(const camera::CahvorModel& camera, const cv::Mat& texture) {
  const int W = camera.size().width_px, H = camera.size().height_px;
  cv::Mat map_x(H, W, CV_32FC1), map_y(H, W, CV_32FC1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      camera::Ray ray;
      EXPECT_TRUE(camera.Unproject(Eigen::Vector2d(x, y), &ray));
      const Eigen::Vector3d& o = ray.origin;
      const Eigen::Vector3d& d = ray.direction;
      // Ground: z = 10 − 0.5 y (nearer down the image). Box front: z = 8.5, |x| < 1.5, |y| < 1.
      Eigen::Vector3d p = o + (10 - 0.5 * o.y() - o.z()) / (d.z() + 0.5 * d.y()) * d;
      const Eigen::Vector3d face = o + (8.5 - o.z()) / d.z() * d;
      const bool box = std::abs(face.x()) < 1.5 && std::abs(face.y()) < 1 && face.z() < p.z();
      if (box) p = face;
      map_x.at<float>(y, x) = static_cast<float>(100 * p.x() + 0.5 * texture.cols + (box ? 37 : 0));
      map_y.at<float>(y, x) = static_cast<float>(100 * p.y() + 0.5 * texture.rows);
    }
  cv::Mat view;
  cv::remap(texture, view, map_x, map_y, cv::INTER_LINEAR);
  return view;
}
const Rendered& RenderedPair() {
  static const Rendered pair = [] {
    Rendered p;
    p.rig = sim::DefaultStereoRig();
    cv::Mat texture(1600, 2400, CV_8UC1);
    cv::theRNG().state = 25;
    cv::randu(texture, 0, 256);
    cv::GaussianBlur(texture, texture, cv::Size(), 2.0);
    p.left = View(p.rig.left, texture);
    p.right = View(p.rig.right, texture);
    return p;
  }();
  return pair;
}

void ExpectSameForEveryThreadCount(const Rendered& pair, const Config& config, int level) {
  StereoOptions base = config.options;
  base.pyramid_level = level;
  const std::string what = config.name + ", level " + std::to_string(level);
  StereoResult one;
  {
    auto pipeline = StereoPipeline::Create(pair.rig.left, pair.rig.right, WithThreads(base, 1));
    ASSERT_TRUE(pipeline) << what;
    ASSERT_TRUE(pipeline->Compute(pair.left, pair.right, &one)) << what;
  }
  ASSERT_GT(one.density, 0.5) << what;
  for (const int threads : kThreadCounts) {
    if (threads == 1) continue;
    auto pipeline =
        StereoPipeline::Create(pair.rig.left, pair.rig.right, WithThreads(base, threads));
    ASSERT_TRUE(pipeline) << what;
    StereoResult many;
    // On the most threads twice: the second frame runs on the kept threads and buffers, as in
    // flight.
    const int frames = threads == kThreadCounts[3] ? 2 : 1;
    for (int frame = 0; frame < frames; ++frame) {
      ASSERT_TRUE(pipeline->Compute(pair.left, pair.right, &many)) << what;
      EXPECT_EQ(FirstDifference(one.disparity, many.disparity), -1)
          << what << ", " << threads << " threads: " << Differences(one.disparity, many.disparity)
          << " pixels differ";
      EXPECT_EQ(FirstDifference(one.range.range_m, many.range.range_m), -1)
          << what << ", " << threads << " threads";
      EXPECT_EQ(FirstDifference(one.range.point_m, many.range.point_m), -1)
          << what << ", " << threads << " threads";
      EXPECT_EQ(one.density, many.density) << what;
      EXPECT_EQ(one.refine.windows, many.refine.windows) << what;
      // The statistics bit for bit (NaN when the refinement is off).
      EXPECT_EQ(std::memcmp(&one.refine, &many.refine, sizeof one.refine), 0) << what;
    }
  }
}

TEST(ThreadCount, ASlopeAndABoxAreBitIdenticalOnAnyThreadCount) {
  const Rendered& pair = RenderedPair();
  ASSERT_FALSE(pair.left.empty());
  // Every configuration at the flight's pyramid level 1 (two bands of 118 rows), the default at
  // level 0 (two of 238) and level 2 (one) too.
  for (const Config& config : Configs())
    ExpectSameForEveryThreadCount(pair, config, 1);
  ExpectSameForEveryThreadCount(pair, Configs()[0], 0);
  ExpectSameForEveryThreadCount(pair, Configs()[0], 2);
}

// Images of few rows (fewer than any band) and of a row count no band height divides.
TEST(ThreadCount, SmallAndOddImagesAreBitIdenticalOnAnyThreadCount) {
  cv::Mat texture(300, 420, CV_8UC1);
  cv::theRNG().state = 11;
  cv::randu(texture, 0, 256);
  cv::GaussianBlur(texture, texture, cv::Size(), 1.5);
  for (const int rows : {12, 40, 97, 211, 300}) {
    const cv::Mat left = texture(cv::Rect(20, 0, 400, rows)).clone();
    const cv::Mat right = texture(cv::Rect(8, 0, 400, rows)).clone();  // 12 px disparity
    for (const Config& config : Configs()) {
      DisparityOptions o{config.options.prefilter, config.options.match, config.options.refine};
      o.match.max_disparity = 32;
      cv::Mat one, many;
      auto single = RectifiedDisparity::Create(o);
      ASSERT_TRUE(single);
      ASSERT_TRUE(single->Compute(left, right, &one)) << config.name << ", " << rows << " rows";
      for (const int threads : kThreadCounts) {
        if (threads == 1) continue;
        o.match.threads = o.refine.threads = o.prefilter.threads = threads;
        auto matcher = RectifiedDisparity::Create(o);
        ASSERT_TRUE(matcher);
        ASSERT_TRUE(matcher->Compute(left, right, &many));
        EXPECT_EQ(FirstDifference(one, many), -1)
            << config.name << ", " << rows << " rows, " << threads << " threads";
      }
    }
  }
}

// Real pairs (Middlebury cones and teddy): what the accuracy figures are measured on.
TEST(SharedDataThreadCount, MiddleburyIsBitIdenticalOnAnyThreadCount) {
  const std::string dir = PALACE_SHARED_DATA_DIR "/stereo";
  for (const bench::Pair& p : bench::kPairs) {
    if (p.name != "cones" && p.name != "teddy") continue;
    const cv::Mat l = cv::imread(dir + "/" + p.left, cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "/" + p.right, cv::IMREAD_GRAYSCALE);
    const cv::Mat truth = bench::LoadTruth(dir, p);
    ASSERT_FALSE(l.empty() || r.empty() || truth.empty()) << p.name;
    for (const Config& config : Configs()) {
      DisparityOptions o{config.options.prefilter, config.options.match, config.options.refine};
      o.match.max_disparity = bench::DisparityRange(truth);
      cv::Mat one;
      {
        auto matcher = RectifiedDisparity::Create(o);
        ASSERT_TRUE(matcher);
        ASSERT_TRUE(matcher->Compute(l, r, &one));
      }
      for (const int threads : kThreadCounts) {
        if (threads == 1) continue;
        o.match.threads = o.refine.threads = o.prefilter.threads = threads;
        auto matcher = RectifiedDisparity::Create(o);
        ASSERT_TRUE(matcher);
        cv::Mat many;
        ASSERT_TRUE(matcher->Compute(l, r, &many));
        EXPECT_EQ(FirstDifference(one, many), -1)
            << p.name << ", " << config.name << ", " << threads
            << " threads: " << Differences(one, many) << " pixels differ";
      }
    }
  }
}

}  // namespace
}  // namespace palace::stereo
