// Step 3 of the landing procedure (thesis §3.3): above the 61 m rule, a rapid descent to
// 30.5 m flown as a spiral of waypoints round the nominal landing point. A rotorcraft that
// comes straight down fast sinks into its own downwash (vortex ring state); along a spiral it
// keeps moving forward into clean air while it loses height.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::mission {

struct SpiralDescent {
  Eigen::Vector2d centre_ne_m{0, 0};  // the nominal landing point
  double ground_d_m = 0;              // the ground's depth there (NED down)
  double from_height_m = 0;           // the vehicle's height above it now
  double to_height_m = 30.5;          // where the spiral ends (thesis: 100 ft)
  double radius_m = 15;
  double drop_per_turn_m = 20;
  double start_bearing_rad = 0;  // where on the circle the spiral begins (from north, east +)
};

// The spiral's waypoints (NED), eight a turn, each lower than the last by drop_per_turn_m / 8,
// the last at to_height_m. Errors: non-finite input, a radius or drop ≤ 0, or from_height_m
// not above to_height_m.
Expected<std::vector<Eigen::Vector3d>> SpiralDescentWaypoints(const SpiralDescent& spiral);

}  // namespace palace::mission
