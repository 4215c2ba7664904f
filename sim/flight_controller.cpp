#include "palace/sim/flight_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace palace::sim {
namespace {

double FcWrapPi(double a) {
  return std::remainder(a, 2.0 * kPi);
}

// The vector of a skew-symmetric matrix (SO(3)'s "vee").
Eigen::Vector3d FcVee(const Eigen::Matrix3d& S) {
  return {S(2, 1), S(0, 2), S(1, 0)};
}

Eigen::Vector2d FcLimitNorm(const Eigen::Vector2d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector2d(v * (max_norm / n)) : v;
}

Status FcCheck(bool ok, const char* what) {
  if (ok) return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument, std::string("flight controller: ") + what);
}

}  // namespace

const char* FlightModeName(FlightMode mode) {
  switch (mode) {
    case FlightMode::kHold:
      return "hold";
    case FlightMode::kWaypoint:
      return "waypoint";
    case FlightMode::kDescent:
      return "descent";
    case FlightMode::kFinalDescent:
      return "final_descent";
    case FlightMode::kLanded:
      return "landed";
  }
  return "hold";
}

Status ValidateFlightControllerOptions(const FlightControllerOptions& o) {
  const auto in = [](double v, double lo, double hi) {
    return std::isfinite(v) && v > lo && v <= hi;
  };
  PALACE_RETURN_IF_ERROR(FcCheck(in(o.max_horizontal_speed_mps, 0, 10),
                                 "max_horizontal_speed_mps must be in (0, 10]"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.max_vertical_speed_mps, 0, 3), "max_vertical_speed_mps must be in (0, 3]"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.max_acceleration_mps2, 0, 5), "max_acceleration_mps2 must be in (0, 5]"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.max_tilt_rad, 0, DegToRad(45.0)), "max_tilt_rad must be in (0, 45 deg]"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.max_yaw_rate_radps, 0, 2), "max_yaw_rate_radps must be in (0, 2]"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.achieved_position_m, 0, 100), "achieved_position_m must be > 0"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.achieved_speed_mps, 0, 10), "achieved_speed_mps must be > 0"));
  PALACE_RETURN_IF_ERROR(
      FcCheck(in(o.touchdown_height_m, 0, 20), "touchdown_height_m must be in (0, 20]"));
  PALACE_RETURN_IF_ERROR(FcCheck(in(o.touchdown_descent_mps, 0, o.max_vertical_speed_mps),
                                 "touchdown_descent_mps must be in (0, max_vertical_speed_mps]"));
  PALACE_RETURN_IF_ERROR(FcCheck(in(o.k_position, 0, 100) && in(o.k_velocity, 0, 100) &&
                                     in(o.k_velocity_integral + 1.0, 0, 101) &&
                                     in(o.k_attitude, 0, 100) && in(o.k_rate, 0, 1000),
                                 "gains must be finite and positive"));
  return Status::Ok();
}

Expected<FlightController> FlightController::Create(const FlightControllerOptions& options,
                                                    const VehicleParameters& params) {
  PALACE_RETURN_IF_ERROR(ValidateFlightControllerOptions(options));
  PALACE_RETURN_IF_ERROR(ValidateVehicleParameters(params));
  return FlightController(options, params);
}

Status FlightController::RequestWaypoint(const Eigen::Vector3d& p_inertial_m, double yaw_rad) {
  if (!p_inertial_m.allFinite() || !std::isfinite(yaw_rad)) {
    return MakeError(ErrorCode::kInvalidArgument, "waypoint request: NaN or inf component");
  }
  if (p_inertial_m.z() >= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "waypoint request: D = " + std::to_string(p_inertial_m.z()) +
                         " m is at or below the ground");
  }
  if (m_mode == FlightMode::kLanded) {
    return MakeError(ErrorCode::kUnsupported, "waypoint request: the vehicle has landed");
  }
  m_target_inertial_m = p_inertial_m;
  m_target_yaw_rad = FcWrapPi(yaw_rad);
  m_has_target = true;
  m_achieved = false;
  m_mode = FlightMode::kWaypoint;
  return Status::Ok();
}

Status FlightController::RequestLanding(const Eigen::Vector2d& ne_m, double yaw_rad) {
  if (!ne_m.allFinite() || !std::isfinite(yaw_rad)) {
    return MakeError(ErrorCode::kInvalidArgument, "landing request: NaN or inf component");
  }
  if (m_mode == FlightMode::kLanded) {
    return MakeError(ErrorCode::kUnsupported, "landing request: the vehicle has landed");
  }
  m_target_inertial_m.head<2>() = ne_m;
  m_target_yaw_rad = FcWrapPi(yaw_rad);
  m_has_target = true;
  m_achieved = false;
  if (m_mode != FlightMode::kFinalDescent) m_mode = FlightMode::kDescent;
  return Status::Ok();
}

Status FlightController::RequestHeading(double yaw_rad) {
  if (!std::isfinite(yaw_rad))
    return MakeError(ErrorCode::kInvalidArgument, "heading request: NaN or inf");
  if (m_mode == FlightMode::kLanded)
    return MakeError(ErrorCode::kUnsupported, "heading request: the vehicle has landed");
  m_target_yaw_rad = FcWrapPi(yaw_rad);
  return Status::Ok();
}

Status FlightController::SetHorizontalSpeedLimit(double speed_mps) {
  if (!(speed_mps >= 0.0 && speed_mps <= 10.0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "speed limit must be in [0, 10] m/s, got " + std::to_string(speed_mps));
  m_speed_limit_mps = speed_mps;
  return Status::Ok();
}

void FlightController::NotifyContact() {
  m_mode = FlightMode::kLanded;
}

Expected<VehicleInputs> FlightController::Step(const NavigationEstimate& nav,
                                               const Eigen::Quaterniond& q_inertial_from_body,
                                               const Eigen::Vector3d& omega_body_radps,
                                               std::optional<double> sonar_height_m) {
  if (!nav.p_inertial_m.allFinite() || !nav.v_inertial_mps.allFinite() ||
      !q_inertial_from_body.coeffs().allFinite() || !omega_body_radps.allFinite() ||
      (sonar_height_m && !std::isfinite(*sonar_height_m))) {
    return MakeError(ErrorCode::kInvalidArgument, "flight controller: non-finite input");
  }
  const FlightControllerOptions& o = m_options;
  const Eigen::Matrix3d R = q_inertial_from_body.normalized().toRotationMatrix();
  if (m_mode == FlightMode::kLanded) return VehicleInputs{};
  if (!m_has_target) {  // no request yet: hold where we are
    m_target_inertial_m = nav.p_inertial_m;
    m_target_yaw_rad = EulerFromRInertialFromBody(R).yaw_rad;
    m_has_target = true;
  }
  if (!m_yaw_initialised) {
    m_yaw_command_rad = EulerFromRInertialFromBody(R).yaw_rad;
    m_yaw_initialised = true;
  }
  const double dt_s = static_cast<double>(m_params.step_us) * 1e-6;
  const double g = m_params.gravity_mps2;

  // Heading: slew towards the request at the yaw-rate limit.
  const double yaw_step = std::clamp(FcWrapPi(m_target_yaw_rad - m_yaw_command_rad),
                                     -o.max_yaw_rate_radps * dt_s, o.max_yaw_rate_radps * dt_s);
  m_yaw_command_rad = FcWrapPi(m_yaw_command_rad + yaw_step);

  // Position → velocity command. Horizontal speed is also capped by √(2 a d) so the vehicle can
  // stop at the waypoint within the acceleration limit.
  const Eigen::Vector3d e_m = m_target_inertial_m - nav.p_inertial_m;
  const Eigen::Vector2d e_h = e_m.head<2>();
  const double v_stop = std::sqrt(2.0 * 0.5 * o.max_acceleration_mps2 * e_h.norm());
  const Eigen::Vector2d v_h_cmd =
      FcLimitNorm(o.k_position * e_h,
                  std::min(m_speed_limit_mps > 0 ? m_speed_limit_mps : o.max_horizontal_speed_mps,
                           v_stop + 0.1));
  double v_d_cmd = 0.0;
  if (m_mode == FlightMode::kHold || m_mode == FlightMode::kWaypoint) {
    v_d_cmd =
        std::clamp(o.k_position * e_m.z(), -o.max_vertical_speed_mps, o.max_vertical_speed_mps);
  } else {
    const double height_m = sonar_height_m ? *sonar_height_m : -nav.p_inertial_m.z();
    if (m_mode == FlightMode::kDescent && height_m < o.touchdown_height_m) {
      m_mode = FlightMode::kFinalDescent;
    }
    v_d_cmd =
        m_mode == FlightMode::kFinalDescent
            ? o.touchdown_descent_mps
            : std::clamp(o.touchdown_descent_mps + o.k_position * (height_m - o.touchdown_height_m),
                         o.touchdown_descent_mps, o.max_vertical_speed_mps);
  }
  const Eigen::Vector3d v_cmd(v_h_cmd.x(), v_h_cmd.y(), v_d_cmd);

  // Velocity → acceleration (PI). The integral estimates the steady disturbance (drag, steady
  // wind): horizontally it integrates only near the commanded velocity, so that an acceleration
  // transient does not wind it up into a speed overshoot (3.6 m/s against a 3 m/s limit without
  // this); vertically always (heave gusts are held better). Clamped.
  const Eigen::Vector3d e_v = v_cmd - nav.v_inertial_mps;
  const bool fc_h_near = e_v.head<2>().norm() < 0.5;
  const Eigen::Vector3d e_v_integrated(fc_h_near ? e_v.x() : 0.0, fc_h_near ? e_v.y() : 0.0,
                                       e_v.z());
  m_velocity_integral_mps2 =
      (m_velocity_integral_mps2 + o.k_velocity_integral * dt_s * e_v_integrated)
          .cwiseMax(-3.0)
          .cwiseMin(3.0);
  Eigen::Vector3d a_cmd = o.k_velocity * e_v + m_velocity_integral_mps2;
  a_cmd.head<2>() = FcLimitNorm(a_cmd.head<2>(), o.max_acceleration_mps2);
  a_cmd.z() = std::clamp(a_cmd.z(), -0.5 * g, 0.5 * g);

  // Acceleration → thrust vector, tilt-limited.
  Eigen::Vector3d f_n = m_params.mass_kg * (a_cmd - Eigen::Vector3d(0, 0, g));
  f_n.head<2>() = FcLimitNorm(f_n.head<2>(), -f_n.z() * std::tan(o.max_tilt_rad));
  const Eigen::Vector3d z_des = -f_n.normalized();
  const Eigen::Vector3d x_c(std::cos(m_yaw_command_rad), std::sin(m_yaw_command_rad), 0.0);
  const Eigen::Vector3d y_des = z_des.cross(x_c).normalized();
  Eigen::Matrix3d R_des;
  R_des << y_des.cross(z_des), y_des, z_des;
  const double thrust_n = std::max(0.0, -f_n.dot(R.col(2)));

  // Attitude → rate → torque.
  const Eigen::Vector3d e_R = 0.5 * FcVee(R_des.transpose() * R - R.transpose() * R_des);
  const Eigen::Vector3d omega_cmd = (-o.k_attitude * e_R).cwiseMax(-1.0).cwiseMin(1.0);
  const Eigen::Vector3d& I = m_params.inertia_body_kgm2;
  const Eigen::Vector3d torque = I.cwiseProduct(o.k_rate * (omega_cmd - omega_body_radps)) +
                                 omega_body_radps.cross(I.cwiseProduct(omega_body_radps)) +
                                 m_params.rate_damping_body_nmspr.cwiseProduct(omega_body_radps);

  if (m_mode == FlightMode::kWaypoint && e_m.norm() < o.achieved_position_m &&
      nav.v_inertial_mps.norm() < o.achieved_speed_mps) {
    m_achieved = true;
  }
  return VehicleInputs{thrust_n, torque};
}

}  // namespace palace::sim
