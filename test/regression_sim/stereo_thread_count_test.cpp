// Results must not depend on the thread count (docs/stereo.md, "Threads"), on the bundled
// default scene (parking_lot's first viewpoint, rendered as palace_render renders it): the
// stereo pipeline's disparities, ranges and points are the same bit for bit on 1, 2, 3 and 7
// threads. Here rather than in test/stereo, whose heap counter and Mesa's LLVM do not share a
// process under ASan; test/stereo/thread_count_test.cpp covers every configuration on GL-free
// scenes.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/world.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace palace {
namespace {

// Pixels whose bytes differ (NaN holes must be holes at the same pixels).
int Differences(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      n += std::memcmp(a.ptr(y, x), b.ptr(y, x), a.elemSize()) != 0;
  return n;
}

TEST(StereoThreadCount, TheBundledSceneIsBitIdenticalOnAnyThreadCount) {
  auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
  ASSERT_TRUE(world) << world.error().message;
  ASSERT_FALSE(world->viewpoints.empty());
  const sim::ViewpointSpec& view = world->viewpoints.front();
  sim::StereoRig rig = sim::DefaultStereoRig();
  rig.camera_pitch_rad = view.camera_pitch_rad;
  auto renderer = sim::StereoRenderer::Create(*world, rig, {});
  ASSERT_TRUE(renderer) << renderer.error().message;
  sim::VehiclePose pose;
  pose.p_inertial_m = view.position_ned_m;
  pose.attitude = view.attitude;
  auto frame = (*renderer)->Render(pose, 0);
  ASSERT_TRUE(frame) << frame.error().message;

  struct Config {
    std::string name;
    stereo::StereoOptions options;
  };
  Config configs[5];
  configs[0].name = "default (semi-global census, 5 paths)";
  configs[1].name = "3 paths, SAD";
  configs[1].options.match.paths = 3;
  configs[1].options.match.cost = stereo::MatchCost::kSad;
  configs[2].name = "bilateral prefilter, block SAD";
  configs[2].options.prefilter.kind = stereo::PrefilterKind::kBilateral;
  configs[2].options.match.mode = stereo::MatchMode::kBlock;
  configs[2].options.match.cost = stereo::MatchCost::kSad;
  configs[3].name = "default at pyramid level 1";
  configs[3].options.pyramid_level = 1;
  configs[4].name = "default at pyramid level 2";
  configs[4].options.pyramid_level = 2;
  for (const Config& c : configs) {
    stereo::StereoResult one;
    for (const int threads : {1, 2, 3, 7}) {
      stereo::StereoOptions o = c.options;
      o.match.threads = o.refine.threads = o.prefilter.threads = threads;
      auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, o);
      ASSERT_TRUE(pipeline) << c.name;
      stereo::StereoResult result;
      ASSERT_TRUE(pipeline->Compute(frame->left.grey_u8, frame->right.grey_u8, &result)) << c.name;
      if (threads == 1) {
        EXPECT_GT(result.density, 0.8) << c.name;
        one = result;
        continue;
      }
      EXPECT_EQ(Differences(one.disparity, result.disparity), 0)
          << c.name << ", " << threads << " threads";
      EXPECT_EQ(Differences(one.range.range_m, result.range.range_m), 0)
          << c.name << ", " << threads << " threads";
      EXPECT_EQ(Differences(one.range.point_m, result.range.point_m), 0)
          << c.name << ", " << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace palace
