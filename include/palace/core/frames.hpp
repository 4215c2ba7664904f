// Frames and rotations (docs/conventions.md is the reference; this header implements it).
//
//   inertial  local NED: x north, y east, z down; origin at take-off.
//   body      helicopter body: x forward, y right, z down.
//   camera    x right, y down, z along the optical axis (as OpenCV and mrcal).
//   rig       the stereo rig frame: the left camera's camera frame. Camera models are
//             expressed in it (left C = 0); eq. 2.9 maps it to the body.
//
// A rotation R_a_from_b maps the coordinates of a vector in frame b to frame a:
// v_a = R_a_from_b * v_b. A rigid transform T_a_from_b maps points: p_a = R p_b + t.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace palace {

// Euler angles of the body in the inertial frame, radians (thesis eq. 2.11: roll φ about x,
// pitch θ about y, yaw ψ about z, applied z-y-x).
struct EulerAngles {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

// E(φ, θ, ψ) of eq. 2.11: body → inertial. E = Rz(ψ) Ry(θ) Rx(φ).
Eigen::Matrix3d RInertialFromBody(const EulerAngles& attitude);

// Inverse of RInertialFromBody for a proper rotation: angles with pitch in [-π/2, π/2] and
// roll, yaw in (-π, π]. At pitch = ±π/2 (gimbal lock) roll is set to 0 and yaw absorbs it.
EulerAngles EulerFromRInertialFromBody(const Eigen::Matrix3d& R_inertial_from_body);

// Eq. 2.9: camera → body for a camera on the body x-z plane pitched by θc about the body y
// axis; θc < 0 points the camera down, θc = -π/2 looks straight down.
//   x_b = sin θc y_c + cos θc z_c,  y_b = x_c,  z_b = cos θc y_c − sin θc z_c.
Eigen::Matrix3d RBodyFromCamera(double camera_pitch_rad);

// Elementary right-handed rotations by an angle in radians (active, about the named axis).
Eigen::Matrix3d RotX(double angle_rad);
Eigen::Matrix3d RotY(double angle_rad);
Eigen::Matrix3d RotZ(double angle_rad);

// A rigid transform p_a = R_a_from_b p_b + t_a_from_b (t is b's origin in a).
struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
  RigidTransform operator*(const RigidTransform& o) const { return {R * o.R, R * o.t + t}; }
  RigidTransform Inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
};

inline constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) {
  return deg * (kPi / 180.0);
}
constexpr double RadToDeg(double rad) {
  return rad * (180.0 / kPi);
}

}  // namespace palace
