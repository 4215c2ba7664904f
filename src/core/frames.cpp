#include "palace/core/frames.hpp"

#include <algorithm>
#include <cmath>

namespace palace {

Eigen::Matrix3d RotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Eigen::Matrix3d RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Eigen::Matrix3d RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d RInertialFromBody(const EulerAngles& e) {
  // Written out as eq. 2.11 rather than as the product, so the equation can be checked.
  const double cf = std::cos(e.roll_rad), sf = std::sin(e.roll_rad);
  const double ct = std::cos(e.pitch_rad), st = std::sin(e.pitch_rad);
  const double cp = std::cos(e.yaw_rad), sp = std::sin(e.yaw_rad);
  Eigen::Matrix3d E;
  E << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,  //
      ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,   //
      -st, sf * ct, cf * ct;
  return E;
}

EulerAngles EulerFromRInertialFromBody(const Eigen::Matrix3d& E) {
  EulerAngles e;
  const double s_pitch = std::clamp(-E(2, 0), -1.0, 1.0);
  e.pitch_rad = std::asin(s_pitch);
  if (std::abs(s_pitch) > 1.0 - 1e-12) {
    // Gimbal lock: only yaw − roll (or yaw + roll) is observable; put it all in yaw.
    e.roll_rad = 0.0;
    e.yaw_rad = std::atan2(-E(0, 1), E(1, 1));
  } else {
    e.roll_rad = std::atan2(E(2, 1), E(2, 2));
    e.yaw_rad = std::atan2(E(1, 0), E(0, 0));
  }
  return e;
}

Eigen::Matrix3d RBodyFromCamera(double camera_pitch_rad) {
  const double c = std::cos(camera_pitch_rad), s = std::sin(camera_pitch_rad);
  Eigen::Matrix3d R;
  R << 0, s, c,  //
      1, 0, 0,   //
      0, c, -s;
  return R;
}

}  // namespace palace
