// Render speed of the simulator (the requirement: a 640×480 stereo pair with truth of a
// parking lot with ≥ 30 cars, ≥ 10 stereo frames/s in software; docs/simulator.md, "Speed").
// Google Benchmark, wall-clock time (llvmpipe renders on several threads, so CPU time would
// flatter it).
//   BM_StereoFrame      what palace_render and the simulator produce per frame: both CAHVOR
//                       cameras (post-warp), grey + exact range, 3D point and object id per
//                       pixel, the laser ray cast. One item = one stereo frame. _ss2, _ss3:
//                       grey supersampled 2×2, 3×3 (edge anti-aliasing).
//   BM_LinearPair       the GL rasterisation alone: two CAHV images with range and ids.
//   BM_LandingTruth     the safe-landing truth of a 40 m square of the lot at 0.1 m (per
//                       world, not per frame: sequences compute it once).
#include <benchmark/benchmark.h>

#include "palace/core/frames.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/scene_renderer.hpp"
#include "palace/sim/stereo_renderer.hpp"

namespace {

using namespace palace;
using namespace palace::sim;

void BM_StereoFrame(benchmark::State& state, GlBackend backend, int supersample) {
  auto world = ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
  if (!world) {
    state.SkipWithError(world.error().message.c_str());
    return;
  }
  StereoRenderer::Options options;
  options.backend = backend;
  options.sensor.noise_sigma_dn = 2.0;
  options.supersample = supersample;
  auto renderer = StereoRenderer::Create(*world, DefaultStereoRig(), options);
  if (!renderer) {
    state.SkipWithError(renderer.error().message.c_str());
    return;
  }
  // 20 m up, south of the lot, facing north, cameras 30° from vertical.
  VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(-28, 0, -20);
  std::uint64_t index = 0;
  StereoFrame frame;
  for (auto _ : state) {
    if (Status st = (*renderer)->RenderInto(pose, index++, &frame); !st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(frame);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["cars"] = static_cast<double>(world->cars.size());
  state.counters["triangles"] = (*renderer)->triangle_count();
  state.SetLabel((*renderer)->gl_renderer());
}
BENCHMARK_CAPTURE(BM_StereoFrame, egl, GlBackend::kEgl, 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, osmesa, GlBackend::kOsmesa, 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, egl_ss2, GlBackend::kEgl, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, osmesa_ss2, GlBackend::kOsmesa, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, egl_ss3, GlBackend::kEgl, 3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_StereoFrame, osmesa_ss3, GlBackend::kOsmesa, 3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_LandingTruth(benchmark::State& state) {
  auto world = ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
  if (!world) {
    state.SkipWithError(world.error().message.c_str());
    return;
  }
  TruthGrid grid;
  grid.center_ne_m = Eigen::Vector2d(-10, 0);
  grid.size_m = 40;
  grid.cell_m = 0.1;
  for (auto _ : state) {
    auto t = ComputeLandingTruth(*world, LanderSpec{}, grid);
    benchmark::DoNotOptimize(t);
  }
  state.counters["cells"] = grid.cells() * grid.cells();
}
BENCHMARK(BM_LandingTruth)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LinearPair(benchmark::State& state, GlBackend backend) {
  auto context = GlContext::Create(backend);
  if (!context) {
    state.SkipWithError(context.error().message.c_str());
    return;
  }
  auto world = ReadWorld(PALACE_SOURCE_DIR "/data/worlds/parking_lot.yaml");
  if (!world) {
    state.SkipWithError(world.error().message.c_str());
    return;
  }
  auto renderer = SceneRenderer::Create(context->get(), *world, 640, 480);
  if (!renderer) {
    state.SkipWithError(renderer.error().message.c_str());
    return;
  }
  // 20 m up, south of the lot, cameras pitched 40° down, 1 m baseline.
  const Eigen::Matrix3d R = RBodyFromCamera(DegToRad(-40));
  const auto left =
      camera::CahvModel::FromPinhole(520, 520, 319.5, 239.5, R, {-28, -0.5, -18}, {640, 480});
  const auto right =
      camera::CahvModel::FromPinhole(520, 520, 319.5, 239.5, R, {-28, 0.5, -18}, {640, 480});
  for (auto _ : state) {
    auto l = (*renderer)->Render(left);
    auto r = (*renderer)->Render(right);
    benchmark::DoNotOptimize(l);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["cars"] = static_cast<double>(world->cars.size());
  state.counters["triangles"] = (*renderer)->triangle_count();
  state.SetLabel((*context)->renderer());
}
BENCHMARK_CAPTURE(BM_LinearPair, egl, GlBackend::kEgl)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_LinearPair, osmesa, GlBackend::kOsmesa)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

// main(): bench_main.cpp.
