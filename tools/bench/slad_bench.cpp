// SLAD speed (the requirement: a 400×400 grid, the whole of SLAD after the range map,
// ≤ 20 ms; docs/slad.md, "Speed"; thesis Fig. 4.19 plots the time against the grid size).
// Google Benchmark.
//   BM_Slad/N   the default scene (data/worlds/parking_lot.yaml, 12 m up, θc −60°) ranged by
//               palace's stereo at full resolution once; then Slad::Run on that range map per
//               iteration: points, elevation map, hazard maps, site selection. N = grid cells
//               per side. The model's rays are computed in the first run, as in flight.
//               One thread (OpenCV's too). Counters: ms per stage, and allocs, the heap
//               allocations (malloc and operator new, from any thread; OpenCV's image
//               buffers included) per frame after the first: the flight loop's should be none.
#include <benchmark/benchmark.h>

#include <memory>
#include <opencv2/core/utility.hpp>

#include "heap_count.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/slad/slad.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace {

using namespace palace;

struct Scene {
  cv::Mat range_m;
  camera::CahvorModel left_rect;
  slad::ViewGeometry view;
  double focal_px = 0;
  std::string error;
};

const Scene& RangedScene() {
  static const Scene scene = [] {
    Scene s;
    auto world = sim::ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
    if (!world) {
      s.error = world.error().message;
      return s;
    }
    const sim::StereoRig rig = sim::DefaultStereoRig();
    auto renderer = sim::StereoRenderer::Create(*world, rig, sim::StereoRenderer::Options{});
    if (!renderer) {
      s.error = renderer.error().message;
      return s;
    }
    sim::VehiclePose pose;
    pose.p_inertial_m = Eigen::Vector3d(-13, 16, -12);
    pose.attitude.yaw_rad = DegToRad(-90);
    auto frame = (*renderer)->Render(pose, 0);
    if (!frame) {
      s.error = frame.error().message;
      return s;
    }
    auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, stereo::StereoOptions{});
    if (!pipeline) {
      s.error = pipeline.error().message;
      return s;
    }
    stereo::StereoResult result;
    if (Status st = pipeline->Compute(frame->left.grey_u8, frame->right.grey_u8, &result); !st) {
      s.error = st.error().message;
      return s;
    }
    s.range_m = result.range.range_m.clone();
    s.left_rect = camera::CahvorModel(pipeline->rectified().left);
    s.focal_px = pipeline->rectified().focal_px;
    s.view.attitude = pose.attitude;
    s.view.camera_pitch_rad = rig.camera_pitch_rad;
    return s;
  }();
  return scene;
}

void BM_Slad(benchmark::State& state) {
  const Scene& scene = RangedScene();
  if (!scene.error.empty()) {
    state.SkipWithError(scene.error.c_str());
    return;
  }
  slad::SladOptions options;
  options.elevation.grid_cells = static_cast<int>(state.range(0));
  options.noise.focal_px = scene.focal_px;
  auto s = slad::Slad::Create(options);
  if (!s) {
    state.SkipWithError(s.error().message.c_str());
    return;
  }
  cv::setNumThreads(1);
  slad::SladTimes times;
  (void)s->Run(scene.range_m, scene.left_rect, scene.view, &times);  // rays, buffers
  double elevation = 0, hazard = 0, select = 0;
  bool found = false;
  long allocations = 0;
  for (auto _ : state) {
    tools::StartCountingAllocations();
    auto site = s->Run(scene.range_m, scene.left_rect, scene.view, &times);
    allocations += tools::StopCountingAllocations();
    if (!site) {
      state.SkipWithError(site.error().message.c_str());
      return;
    }
    found = site->found;
    elevation += times.elevation_ms;
    hazard += times.hazard_ms;
    select += times.select_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["elevation_ms"] = elevation / n;
  state.counters["hazard_ms"] = hazard / n;
  state.counters["select_ms"] = select / n;
  state.counters["found"] = found ? 1 : 0;
  state.counters["allocs"] = static_cast<double>(allocations) / n;
}
BENCHMARK(BM_Slad)->DenseRange(100, 500, 100)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// main(): bench_main.cpp.
