// Pose trajectories for rendered sequences (thesis §4.2: hover with turbulence, descent onto
// the tracked point), as CSV files that palace_render reads and palace_trajectory writes.
//
// CSV form (header required, '#' lines ignored), one row per frame, times increasing:
//   t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg
// Positions are the helicopter body reference point in the inertial NED frame; angles eq. 2.11.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::sim {

struct TrajectorySample {
  double t_s = 0;
  VehiclePose pose;
};
using Trajectory = std::vector<TrajectorySample>;

// Errors name the file, line and column ("traj.csv: line 4: down_m: not a number").
Expected<Trajectory> ParseTrajectoryCsv(const std::string& text, const std::string& source_name);
Expected<Trajectory> ReadTrajectoryCsv(const std::string& path);
std::string TrajectoryToCsv(const Trajectory& trajectory);

// Turbulence as the thesis grades it (low / medium / high, §4.2.2): a Gauss–Markov (first-order,
// exponentially correlated) disturbance of position and attitude. level 0 is calm air, 1 is
// "medium": position σ 0.25 m with 2 s correlation, attitude σ 1.5° with 0.5 s correlation;
// the σ scale with the level.
struct Turbulence {
  double level = 1.0;
  double position_sigma_m = 0.25;
  double position_tau_s = 2.0;
  double attitude_sigma_rad = 0.02618;  // 1.5°
  double attitude_tau_s = 0.5;
};

struct HoverOptions {
  Eigen::Vector3d center_ned_m{0.0, 0.0, -12.0};
  double yaw_rad = 0.0;
  double duration_s = 20.0;
  double rate_hz = 10.0;
  Turbulence turbulence;
  std::uint64_t seed = 1;
};

// Descent along a straight glide slope toward a point above the target, facing it, at constant
// speed, ending at final_height_m above the target's ground.
struct GlideOptions {
  Eigen::Vector3d start_ned_m{-17.3, 0.0, -30.0};
  Eigen::Vector2d target_ne_m{0.0, 0.0};
  double glide_slope_rad = 1.0471975511965976;  // 60° below horizontal: along a θc = −60° camera
  double speed_mps = 2.0;
  double final_height_m = 3.0;
  double rate_hz = 10.0;
  Turbulence turbulence;
  std::uint64_t seed = 1;
};

// Errors name the option; the glide's start must be above the final height and the slope in
// (0°, 90°]; its direction comes from start and target, so the slope is met by moving the start
// along the line from the target through it.
Expected<Trajectory> HoverTrajectory(const HoverOptions& options);
Expected<Trajectory> GlideSlopeTrajectory(const GlideOptions& options);

}  // namespace palace::sim
