#include "palace/sim/stereo_rig.hpp"

#include <cmath>

#include "format_number.hpp"
#include "palace/camera/model_io.hpp"

namespace palace::sim {

using internal::FormatNumber;

StereoRig DefaultStereoRig() {
  return *DefaultStereoRigOfSize(640, 480);
}

Expected<StereoRig> DefaultStereoRigOfSize(int width_px, int height_px) {
  if (width_px < 64 || width_px > 4096 || width_px * 3 != height_px * 4)
    return MakeError(ErrorCode::kInvalidArgument,
                     "built-in rig: the size must be 4:3 and 64 to 4096 px wide, got " +
                         std::to_string(width_px) + "x" + std::to_string(height_px));
  const double s = width_px / 640.0;
  // Pixel centres: (0, 0) is the top-left pixel's centre, so u' = s (u + 0.5) − 0.5.
  auto c = [s](double c_px) { return s * (c_px + 0.5) - 0.5; };
  const camera::ImageSize size{width_px, height_px};
  camera::CahvorIntrinsics left;
  left.fx_px = 520.0 * s;
  left.fy_px = 520.0 * s;
  left.cx_px = c(319.5);
  left.cy_px = c(239.5);
  left.r1 = -0.05;
  left.r2 = 0.01;
  camera::CahvorIntrinsics right = left;
  right.cx_px = c(321.0);
  right.cy_px = c(238.0);
  right.r1 = -0.048;
  RigidTransform T_rig_from_right;
  T_rig_from_right.R = RotY(DegToRad(0.2)) * RotX(DegToRad(-0.1));
  T_rig_from_right.t = Eigen::Vector3d(1.0, 0.0, 0.0);
  StereoRig rig;
  rig.left = camera::CahvorModel::FromIntrinsics(left, RigidTransform{}, size);
  rig.right = camera::CahvorModel::FromIntrinsics(right, T_rig_from_right, size);
  return rig;
}

Expected<StereoRig> ReadStereoRig(const std::string& left_path, const std::string& right_path,
                                  double camera_pitch_rad) {
  PALACE_RETURN_IF_ERROR(ValidateCameraPitch(camera_pitch_rad));
  StereoRig rig;
  rig.camera_pitch_rad = camera_pitch_rad;
  for (auto [path, model] :
       {std::pair{&left_path, &rig.left}, std::pair{&right_path, &rig.right}}) {
    auto m = camera::ReadCahvorModel(*path);
    if (!m) return m.error();
    if (!m->size().known())
      return MakeError(ErrorCode::kInvalidArgument, *path + ": the model has no image size");
    *model = *m;
  }
  if (rig.left.size().width_px != rig.right.size().width_px ||
      rig.left.size().height_px != rig.right.size().height_px) {
    return MakeError(ErrorCode::kInvalidArgument,
                     right_path + ": image size differs from the left model's");
  }
  const Eigen::Vector3d b = rig.right.C() - rig.left.C();
  const Eigen::Vector3d x_left = rig.left.H() - rig.left.H().dot(rig.left.A()) * rig.left.A();
  if (b.norm() < 1e-3 || b.normalized().dot(x_left.normalized()) < std::cos(DegToRad(30))) {
    return MakeError(ErrorCode::kInvalidArgument,
                     right_path + ": the cameras are not side by side (baseline " +
                         FormatNumber(b.norm()) + " m, not along the left camera's x axis)");
  }
  return rig;
}

Status ValidatePose(const VehiclePose& pose) {
  const char* names[3] = {"N", "E", "D"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(pose.p_inertial_m(i)))
      return MakeError(ErrorCode::kInvalidArgument,
                       std::string("pose: ") + names[i] + " must be finite");
  }
  const double angles[3] = {pose.attitude.roll_rad, pose.attitude.pitch_rad, pose.attitude.yaw_rad};
  const char* angle_names[3] = {"roll", "pitch", "yaw"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(angles[i]))
      return MakeError(ErrorCode::kInvalidArgument,
                       std::string("pose: ") + angle_names[i] + " must be finite");
    if (i < 2 && std::abs(angles[i]) >= DegToRad(90))
      return MakeError(ErrorCode::kInvalidArgument, std::string("pose: |") + angle_names[i] +
                                                        "| must be below 90 deg, got " +
                                                        FormatNumber(RadToDeg(angles[i])));
  }
  if (pose.p_inertial_m.z() >= 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "pose: D = " + FormatNumber(pose.p_inertial_m.z()) +
                         " m is at or below the ground (D = 0; heights are negative D)");
  }
  return Status::Ok();
}

Status ValidatePoseOverWorld(const VehiclePose& pose, const World& world) {
  PALACE_RETURN_IF_ERROR(ValidatePose(pose));
  const Eigen::Vector2d& size = world.ground.size_m;
  const char* names[2] = {"N", "E"};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(pose.p_inertial_m(i)) > 1.5 * size(i))
      return MakeError(ErrorCode::kInvalidArgument,
                       std::string("pose: ") + names[i] + " = " +
                           FormatNumber(pose.p_inertial_m(i)) +
                           " m is too far from the world's ground (" + FormatNumber(size(i)) +
                           " m across, centred on 0: |" + names[i] + "| at most " +
                           FormatNumber(1.5 * size(i)) + " m)");
  }
  const double max_height_m = 10 * size.maxCoeff();
  if (-pose.p_inertial_m.z() > max_height_m)
    return MakeError(ErrorCode::kInvalidArgument,
                     "pose: D = " + FormatNumber(pose.p_inertial_m.z()) +
                         " m is too high above the world's ground (at most " +
                         FormatNumber(max_height_m) + " m up: 10 ground sizes)");
  return Status::Ok();
}

Status ValidateCameraPitch(double camera_pitch_rad) {
  if (!std::isfinite(camera_pitch_rad) || std::abs(camera_pitch_rad) > DegToRad(90) + 1e-12) {
    return MakeError(ErrorCode::kInvalidArgument, "camera pitch must be in [-90, 90] deg, got " +
                                                      FormatNumber(RadToDeg(camera_pitch_rad)));
  }
  return Status::Ok();
}

RigidTransform TBodyFromRig(const StereoRig& rig) {
  RigidTransform T;
  T.R = RBodyFromCamera(rig.camera_pitch_rad);
  // The rod's centre, halfway between the cameras, at rod_center_body_m.
  const Eigen::Vector3d center_rig = 0.5 * (rig.left.C() + rig.right.C());
  T.t = rig.rod_center_body_m - T.R * center_rig;
  return T;
}

RigidTransform TInertialFromBody(const VehiclePose& pose) {
  return {RInertialFromBody(pose.attitude), pose.p_inertial_m};
}

camera::CahvorModel TransformModel(const camera::CahvorModel& m, const RigidTransform& T) {
  const camera::CahvModel cahv(T * m.C(), T.R * m.A(), T.R * m.H(), T.R * m.V(), m.size());
  return camera::CahvorModel(cahv, T.R * m.O(), m.R());
}

PosedRig PoseRig(const StereoRig& rig, const VehiclePose& pose) {
  const RigidTransform T = TInertialFromBody(pose) * TBodyFromRig(rig);
  PosedRig out;
  out.left = TransformModel(rig.left, T);
  out.right = TransformModel(rig.right, T);
  out.laser_origin_ned_m = out.left.C();
  out.laser_direction_ned = out.left.A().normalized();
  return out;
}

}  // namespace palace::sim
