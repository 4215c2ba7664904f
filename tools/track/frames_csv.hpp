// palace_render's sequence index (frames.csv) read for palace_track: one row per frame with its
// time, true pose, laser and the true pixel of the tracked point (tools/palace_render.cpp).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::tools {

struct FrameRow {
  int frame = 0;
  double t_s = 0;
  // Truth (NaN where the file has no such column): body reference point, inertial NED, metres.
  Eigen::Vector3d p_true_ned_m =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  EulerAngles attitude;  // radians, eq. 2.11; always finite
  // The laser as the sensor gave it: NaN for an empty field (no return) or "nan".
  double laser_measured_m = std::numeric_limits<double>::quiet_NaN();
  // The tracked world point's true left pixel; NaN when the field is empty.
  Eigen::Vector2d track_true_px{std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::quiet_NaN()};
  bool track_visible = false;

  bool has_true_position() const { return p_true_ned_m.allFinite(); }
  bool has_true_pixel() const { return track_true_px.allFinite() && track_visible; }
};

// Columns by header name. Required: frame, t_s, roll_deg, pitch_deg, yaw_deg,
// laser_measured_m; north_m/east_m/down_m and track_u/track_v/track_visible are truth, optional.
// Refused, naming the file, line and column: a missing required column, a field that is not a
// number, a non-finite attitude or time, a time not after the previous row's, a frame number
// that is not a whole number ≥ 0 or not increasing, and a file without rows.
Expected<std::vector<FrameRow>> ReadFramesCsv(const std::string& path);

}  // namespace palace::tools
