// Render speed of the simulator (issue 3's figure: a 640×480 stereo pair with range truth of
// a parking lot with ≥ 30 cars, ≥ 10 stereo frames/s in software). Google Benchmark; one
// "item" is one stereo pair (two grey images + two range images). Wall-clock time: llvmpipe
// renders on several threads, so CPU time would flatter it.
#include <benchmark/benchmark.h>

#include "palace/core/frames.hpp"
#include "palace/sim/scene_renderer.hpp"

namespace {

using namespace palace;
using namespace palace::sim;

void BM_RenderStereoPair(benchmark::State& state, GlBackend backend) {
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
BENCHMARK_CAPTURE(BM_RenderStereoPair, egl, GlBackend::kEgl)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RenderStereoPair, osmesa, GlBackend::kOsmesa)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
