// The inner-loop flight controller that stands in for the RMAX's CLAW control law (thesis §3.2):
// it takes the mission's vehicle waypoint and heading requests (Table 3.2), flies there within
// speed, acceleration and tilt limits, reports "waypoint achieved", and flies its own touchdown.
//
// Cascade, each loop a few times slower than the one inside it:
//   position → velocity command (P, limited to the horizontal / vertical speed limits)
//   velocity → acceleration command (PI: the integral takes up drag and steady wind)
//   acceleration → thrust vector: tilt ≤ max_tilt, thrust along −body z, heading from the request
//   attitude error (SO(3), Lee et al.) → body-rate command → body torque (P on rate, plus ω × Iω)
// Navigation: the caller gives a position/velocity estimate each step (GPS or palace's MPE; the
// controller does not know which) and the attitude and body rates (the attitude sensor).
// Touchdown: after RequestLanding the controller holds (N, E) and descends at the vertical speed
// limit until the sonar height (skids above the surface) is below touchdown_height_m, then at
// touchdown_descent_mps until NotifyContact (skid switches); then thrust is cut to idle.
// Fixed step, no allocation, deterministic.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/vehicle_model.hpp"

namespace palace::sim {

struct FlightControllerOptions {
  double max_horizontal_speed_mps = 3.0;  // ≤ 10 m/s for this use
  double max_vertical_speed_mps = 1.0;    // ≤ 3 m/s
  double max_acceleration_mps2 = 2.5;     // horizontal
  double max_tilt_rad = DegToRad(30.0);
  double max_yaw_rate_radps = DegToRad(30.0);
  double achieved_position_m = 0.5;  // waypoint achieved: within this distance ...
  double achieved_speed_mps = 0.3;   // ... and slower than this
  double touchdown_height_m = 2.0;   // sonar height below which the final descent begins
  double touchdown_descent_mps = 0.3;
  // Gains (1/s): position, velocity, velocity integral (1/s²), attitude, body rate.
  double k_position = 0.8;
  double k_velocity = 2.0;
  double k_velocity_integral = 0.4;
  double k_attitude = 6.0;
  double k_rate = 25.0;
};
// Limits within the class (speed ≤ 10 / 3 m/s, tilt in (0, 45°]), positive gains.
Status ValidateFlightControllerOptions(const FlightControllerOptions& options);

struct NavigationEstimate {
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_inertial_mps = Eigen::Vector3d::Zero();
};

enum class FlightMode { kHold, kWaypoint, kDescent, kFinalDescent, kLanded };
const char* FlightModeName(FlightMode mode);

class FlightController {
 public:
  // params: the nominal vehicle (mass, inertia, step) the control law is tuned for.
  static Expected<FlightController> Create(const FlightControllerOptions& options,
                                           const VehicleParameters& params);

  // A vehicle waypoint (NED, m) and heading request (rad). Refused, keeping the current request,
  // when non-finite or at or below the ground (D ≥ 0).
  Status RequestWaypoint(const Eigen::Vector3d& p_inertial_m, double yaw_rad);
  // Land at (N, E) with the given heading: descend, final descent on sonar, wait for contact.
  Status RequestLanding(const Eigen::Vector2d& ne_m, double yaw_rad);
  // The skids touched (from the touchdown detector or skid switches).
  void NotifyContact();
  // Heading alone (vehicle_heading_t): the position target stays.
  Status RequestHeading(double yaw_rad);
  // Horizontal speed limit for the flight from now on (vehicle_waypoint_t.speed_mps), in
  // (0, 10] m/s; 0 restores the options' limit.
  Status SetHorizontalSpeedLimit(double speed_mps);

  // One control step: thrust and torque for the next vehicle step. attitude and rates are the
  // vehicle's; sonar_height_m is the skids' height above the surface below (nullopt: no return,
  // the estimate's height −D is used). Non-finite inputs are refused (no output change).
  Expected<VehicleInputs> Step(const NavigationEstimate& nav,
                               const Eigen::Quaterniond& q_inertial_from_body,
                               const Eigen::Vector3d& omega_body_radps,
                               std::optional<double> sonar_height_m);

  FlightMode mode() const { return m_mode; }
  // True once the current waypoint request has been achieved (latched until the next request).
  bool waypoint_achieved() const { return m_achieved; }
  const Eigen::Vector3d& target_inertial_m() const { return m_target_inertial_m; }

 private:
  FlightController(const FlightControllerOptions& options, const VehicleParameters& params)
      : m_options(options), m_params(params) {}
  FlightControllerOptions m_options;
  VehicleParameters m_params;
  FlightMode m_mode = FlightMode::kHold;
  bool m_has_target = false;
  bool m_achieved = false;
  Eigen::Vector3d m_target_inertial_m = Eigen::Vector3d::Zero();
  double m_target_yaw_rad = 0.0;
  double m_speed_limit_mps = 0.0;  // 0: the options' limit
  double m_yaw_command_rad = 0.0;
  bool m_yaw_initialised = false;
  Eigen::Vector3d m_velocity_integral_mps2 = Eigen::Vector3d::Zero();
};

}  // namespace palace::sim
