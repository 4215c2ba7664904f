// One simulated stereo frame: both CAHVOR cameras of the rig rendered at a vehicle pose, with
// per-pixel truth, the laser's true and measured range, and sensor effects on the images.
// What palace_render writes and what the simulator's camera process will publish.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "palace/sim/cahvor_renderer.hpp"
#include "palace/sim/gl_context.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/sensor_model.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

struct StereoFrame {
  PosedRig rig;              // both models and the laser axis in the inertial frame
  RenderedView left, right;  // grey with sensor effects applied; truth is noise-free
  std::optional<double> laser_true_m, laser_measured_m;  // nullopt: no return
};

class StereoRenderer {
 public:
  struct Options {
    GlBackend backend = GlBackend::kAuto;
    SensorModel sensor;
    RangefinderErrorModel laser;
    std::uint64_t seed = 1;  // sensor noise and laser errors; the same seed, the same frames
    int supersample = 1;     // grey samples per pixel and axis, 1 … kMaxSupersample (edge AA)
    bool truth = true;       // false: grey images only (CahvorRenderer::set_compute_truth)
  };
  static Expected<std::unique_ptr<StereoRenderer>> Create(const World& world, const StereoRig& rig,
                                                          const Options& options);

  // frame_index seeds this frame's sensor noise, so frames can be rendered in any order.
  Expected<StereoFrame> Render(const VehiclePose& pose, std::uint64_t frame_index);
  // The same into an existing frame: its images are reused (no allocation after the first).
  Status RenderInto(const VehiclePose& pose, std::uint64_t frame_index, StereoFrame* frame);

  const StereoRig& rig() const { return m_rig; }
  std::string gl_renderer() const { return m_context->renderer(); }
  int triangle_count() const { return m_caster->triangle_count(); }
  // Exact rays into the same world (occlusion tests, truth of chosen points).
  const WorldRayCaster& ray_caster() const { return *m_caster; }
  double laser_bias_m() const { return m_rangefinder->bias_m(); }
  // Both cameras' exposure relative to nominal, applied before quantisation (a shutter-time
  // change; Options::sensor.exposure_gain is a digital gain after it). 0.05 – 20.
  Status SetExposureGain(double gain);

 private:
  StereoRenderer() = default;
  StereoRig m_rig;
  Options m_options;
  std::unique_ptr<GlContext> m_context;
  std::unique_ptr<CahvorRenderer> m_left, m_right;
  std::unique_ptr<WorldRayCaster> m_caster;
  std::unique_ptr<SimulatedRangefinder> m_rangefinder;
};

}  // namespace palace::sim
