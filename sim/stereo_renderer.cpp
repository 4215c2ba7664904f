#include "palace/sim/stereo_renderer.hpp"

#include <string>

namespace palace::sim {

Expected<std::unique_ptr<StereoRenderer>> StereoRenderer::Create(const World& world,
                                                                 const StereoRig& rig,
                                                                 const Options& options) {
  PALACE_RETURN_IF_ERROR(ValidateWorld(world));
  PALACE_RETURN_IF_ERROR(ValidateSensorModel(options.sensor));
  PALACE_RETURN_IF_ERROR(ValidateCameraPitch(rig.camera_pitch_rad));
  PALACE_RETURN_IF_ERROR(ValidateSupersample(options.supersample));
  std::unique_ptr<StereoRenderer> r(new StereoRenderer());
  r->m_rig = rig;
  r->m_options = options;
  auto context = GlContext::Create(options.backend);
  if (!context) return context.error();
  r->m_context = std::move(*context);
  auto left = CahvorRenderer::Create(r->m_context.get(), world, rig.left, options.supersample);
  if (!left) return left.error().WithContext("left camera");
  auto right = CahvorRenderer::Create(r->m_context.get(), world, rig.right, options.supersample);
  if (!right) return right.error().WithContext("right camera");
  r->m_left = std::move(*left);
  r->m_right = std::move(*right);
  r->m_left->set_compute_truth(options.truth);
  r->m_right->set_compute_truth(options.truth);
  r->m_caster = std::make_unique<WorldRayCaster>(world);
  r->m_rangefinder = std::make_unique<SimulatedRangefinder>(
      options.laser, static_cast<std::uint32_t>(options.seed * 2654435761u + 17u));
  return r;
}

Expected<StereoFrame> StereoRenderer::Render(const VehiclePose& pose, std::uint64_t frame_index) {
  StereoFrame frame;
  PALACE_RETURN_IF_ERROR(RenderInto(pose, frame_index, &frame));
  return frame;
}

Status StereoRenderer::SetExposureGain(double gain) {
  if (!(gain >= 0.05 && gain <= 20.0))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "stereo renderer: exposure gain must be in [0.05, 20], got " + std::to_string(gain));
  m_left->set_exposure_gain(gain);
  m_right->set_exposure_gain(gain);
  return Status::Ok();
}

Status StereoRenderer::RenderInto(const VehiclePose& pose, std::uint64_t frame_index,
                                  StereoFrame* frame) {
  PALACE_RETURN_IF_ERROR(ValidatePose(pose));
  frame->rig = PoseRig(m_rig, pose);
  if (Status st = m_left->RenderInto(frame->rig.left, &frame->left); !st)
    return st.error().WithContext("left camera");
  if (Status st = m_right->RenderInto(frame->rig.right, &frame->right); !st)
    return st.error().WithContext("right camera");
  // Independent noise per camera and frame, from one seed.
  const std::uint64_t base = m_options.seed * 0x9E3779B97F4A7C15ull + frame_index * 2;
  ApplySensorModel(m_options.sensor, base, &frame->left.grey_u8);
  ApplySensorModel(m_options.sensor, base + 1, &frame->right.grey_u8);
  frame->laser_true_m =
      m_caster->Cast(frame->rig.laser_origin_ned_m, frame->rig.laser_direction_ned);
  frame->laser_measured_m = m_rangefinder->Measure(frame->laser_true_m);
  return Status::Ok();
}

}  // namespace palace::sim
