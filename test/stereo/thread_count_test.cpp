// Issue 25: a result must not depend on the thread count (flight logs are replayed and compared
// across machines with other core counts). The whole pipeline on 1, 2, 3 and 7 threads, every
// matcher configuration, the bilateral prefilter: bit-identical disparities (NaN holes included),
// range maps and refinement statistics.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "bench/middlebury.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/world.hpp"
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

// The bundled default scene (parking_lot's first viewpoint, as palace_render renders it).
struct Rendered {
  sim::StereoRig rig;
  cv::Mat left, right;
};
const Rendered& RenderedPair() {
  static const Rendered pair = [] {
    Rendered p;
    auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
    EXPECT_TRUE(world) << world.error().message;
    if (!world || world->viewpoints.empty()) return p;
    const sim::ViewpointSpec& view = world->viewpoints.front();
    p.rig = sim::DefaultStereoRig();
    p.rig.camera_pitch_rad = view.camera_pitch_rad;
    auto renderer = sim::StereoRenderer::Create(*world, p.rig, {});
    EXPECT_TRUE(renderer) << renderer.error().message;
    if (!renderer) return p;
    sim::VehiclePose pose;
    pose.p_inertial_m = view.position_ned_m;
    pose.attitude = view.attitude;
    auto frame = (*renderer)->Render(pose, 0);
    EXPECT_TRUE(frame) << frame.error().message;
    if (!frame) return p;
    p.left = frame->left.grey_u8.clone();
    p.right = frame->right.grey_u8.clone();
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
    // Twice: the second frame runs on the kept threads and buffers, as in flight.
    for (int frame = 0; frame < 2; ++frame) {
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

TEST(ThreadCount, RenderedPairIsBitIdenticalOnAnyThreadCount) {
  const Rendered& pair = RenderedPair();
  ASSERT_FALSE(pair.left.empty());
  for (const Config& config : Configs())
    ExpectSameForEveryThreadCount(pair, config, 0);
  // The flight setting's smaller image (fewer rows to split).
  ExpectSameForEveryThreadCount(pair, Configs()[0], 1);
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

// Real pairs (Middlebury cones and Motorcycle): what the accuracy figures are measured on.
TEST(SharedDataThreadCount, MiddleburyIsBitIdenticalOnAnyThreadCount) {
  const std::string dir = PALACE_SHARED_DATA_DIR "/stereo";
  for (const bench::Pair& p : bench::kPairs) {
    if (p.name != "cones" && p.name != "Motorcycle") continue;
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
