#include "palace/mpe/waypoint_geometry.hpp"

#include <cmath>
#include <limits>

#include "palace/core/frames.hpp"

namespace palace::mpe {

double FocalLengthFromFov(double width_px, double fov_rad) {
  return (width_px / 2) / std::tan(fov_rad / 2);  // eq. 2.8
}

double HeightAboveGroundEq31(double range_m, double camera_pitch_rad, double roll_rad,
                             double pitch_rad) {
  return range_m * std::cos(kPi / 2 + camera_pitch_rad + pitch_rad) * std::cos(roll_rad);
}

Eigen::Vector2d ViewpointNorthEast(const Eigen::Vector2d& site_north_east_m, double height_m,
                                   double yaw_rad, double camera_pitch_rad) {
  const double standoff_m = height_m * std::tan(kPi / 2 + camera_pitch_rad);
  return {site_north_east_m.x() - standoff_m * std::cos(yaw_rad),   // eq. 3.2 (NED: see header)
          site_north_east_m.y() - standoff_m * std::sin(yaw_rad)};  // eq. 3.3
}

GroundFootprint ViewFootprint(double height_m, double camera_pitch_rad, double hfov_rad,
                              double vfov_rad) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double a = kPi / 2 + camera_pitch_rad;
  GroundFootprint f;
  f.width_m = 2 * height_m * std::tan(hfov_rad / 2) * std::cos(a - vfov_rad / 2);  // eq. 3.4
  // The top edge at or above the horizon: the far edge never meets the ground.
  const bool far_on_ground = camera_pitch_rad + vfov_rad / 2 < 0;
  f.length_m =
      far_on_ground
          ? height_m * (std::tan(a + vfov_rad / 2) - std::tan(a - vfov_rad / 2))  // eq. 3.5
          : kInf;
  // An edge row at unit depth is 2 tan(α_h / 2) wide; its depth is H over the down component
  // of (0, ±tan(α_v / 2), 1) in a level body (eq. 2.10).
  const double t = std::tan(vfov_rad / 2);
  const double c = std::cos(camera_pitch_rad), s = std::sin(camera_pitch_rad);
  const double width_per_depth = 2 * std::tan(hfov_rad / 2);
  f.near_width_m = width_per_depth * height_m / (t * c - s);
  f.far_width_m = far_on_ground ? width_per_depth * height_m / (-t * c - s) : kInf;
  return f;
}

}  // namespace palace::mpe
