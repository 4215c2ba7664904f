#include "palace/mission/spiral_descent.hpp"

#include <cmath>
#include <numbers>

namespace palace::mission {

Expected<std::vector<Eigen::Vector3d>> SpiralDescentWaypoints(const SpiralDescent& s) {
  if (!s.centre_ne_m.allFinite() || !std::isfinite(s.ground_d_m) ||
      !std::isfinite(s.from_height_m) || !std::isfinite(s.to_height_m) ||
      !std::isfinite(s.start_bearing_rad))
    return MakeError(ErrorCode::kInvalidArgument, "spiral descent: non-finite input");
  if (!(s.radius_m > 0) || !(s.drop_per_turn_m > 0) || !std::isfinite(s.radius_m) ||
      !std::isfinite(s.drop_per_turn_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "spiral descent: the radius and the drop per turn must be > 0");
  if (!(s.from_height_m > s.to_height_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "spiral descent: the vehicle must be above the spiral's end height");
  constexpr int kPerTurn = 8;
  const double step_m = s.drop_per_turn_m / kPerTurn;
  const int n = static_cast<int>(std::ceil((s.from_height_m - s.to_height_m) / step_m));
  std::vector<Eigen::Vector3d> waypoints;
  waypoints.reserve(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const double bearing = s.start_bearing_rad + 2 * std::numbers::pi * k / kPerTurn;
    const double height = std::max(s.to_height_m, s.from_height_m - k * step_m);
    waypoints.emplace_back(s.centre_ne_m.x() + s.radius_m * std::cos(bearing),
                           s.centre_ne_m.y() + s.radius_m * std::sin(bearing),
                           s.ground_d_m - height);
  }
  return waypoints;
}

}  // namespace palace::mission
