#include "palace/sim/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace palace::sim {
namespace {

// The integrated quantities as one vector: p(3) v(3) q(4: w x y z) ω(3).
using VehicleVec13 = Eigen::Matrix<double, 13, 1>;

VehicleVec13 VehiclePack(const VehicleState& s) {
  VehicleVec13 x;
  x << s.p_inertial_m, s.v_inertial_mps, s.q_inertial_from_body.w(), s.q_inertial_from_body.x(),
      s.q_inertial_from_body.y(), s.q_inertial_from_body.z(), s.omega_body_radps;
  return x;
}

VehicleState VehicleUnpack(const VehicleVec13& x) {
  VehicleState s;
  s.p_inertial_m = x.segment<3>(0);
  s.v_inertial_mps = x.segment<3>(3);
  s.q_inertial_from_body = Eigen::Quaterniond(x(6), x(7), x(8), x(9)).normalized();
  s.omega_body_radps = x.segment<3>(10);
  return s;
}

VehicleVec13 VehicleDerivative(const VehicleParameters& P, const VehicleVec13& x, double thrust_n,
                               const Eigen::Vector3d& torque_body_nm,
                               const Eigen::Vector3d& wind_inertial_mps) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x(6), x(7), x(8), x(9)).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Vector3d v = x.segment<3>(3);
  const Eigen::Vector3d w = x.segment<3>(10);
  const Eigen::Vector3d v_air_body = R.transpose() * (v - wind_inertial_mps);
  const Eigen::Vector3d drag_body =
      -(P.drag_linear_body_nspm.cwiseProduct(v_air_body) +
        P.drag_quadratic_body_ns2pm2.cwiseProduct(v_air_body.cwiseAbs().cwiseProduct(v_air_body)));
  const Eigen::Vector3d f_body = Eigen::Vector3d(0, 0, -thrust_n) + drag_body;
  const Eigen::Vector3d a = R * f_body / P.mass_kg + Eigen::Vector3d(0, 0, P.gravity_mps2);
  const Eigen::Vector3d& I = P.inertia_body_kgm2;
  const Eigen::Vector3d Iw = I.cwiseProduct(w);
  const Eigen::Vector3d wdot =
      (torque_body_nm - P.rate_damping_body_nmspr.cwiseProduct(w) - w.cross(Iw)).cwiseQuotient(I);
  // q̇ = ½ q ⊗ (0, ω_body).
  const Eigen::Quaterniond qw(0.0, w.x(), w.y(), w.z());
  const Eigen::Quaterniond qdot = q * qw;
  VehicleVec13 d;
  d << v, a, 0.5 * qdot.w(), 0.5 * qdot.x(), 0.5 * qdot.y(), 0.5 * qdot.z(), wdot;
  return d;
}

Status VehiclePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string("vehicle: ") + name + " must be finite and > 0");
  }
  return Status::Ok();
}

}  // namespace

Status ValidateVehicleParameters(const VehicleParameters& p) {
  PALACE_RETURN_IF_ERROR(VehiclePositive(p.mass_kg, "mass_kg"));
  PALACE_RETURN_IF_ERROR(VehiclePositive(p.max_thrust_n, "max_thrust_n"));
  PALACE_RETURN_IF_ERROR(VehiclePositive(p.gravity_mps2, "gravity_mps2"));
  for (int i = 0; i < 3; ++i) {
    PALACE_RETURN_IF_ERROR(VehiclePositive(p.inertia_body_kgm2[i], "inertia_body_kgm2"));
    PALACE_RETURN_IF_ERROR(VehiclePositive(p.max_torque_body_nm[i], "max_torque_body_nm"));
    PALACE_RETURN_IF_ERROR(
        VehiclePositive(p.drag_linear_body_nspm[i] + 1.0, "drag_linear_body_nspm"));
    PALACE_RETURN_IF_ERROR(
        VehiclePositive(p.drag_quadratic_body_ns2pm2[i] + 1.0, "drag_quadratic_body_ns2pm2"));
    PALACE_RETURN_IF_ERROR(
        VehiclePositive(p.rate_damping_body_nmspr[i] + 1.0, "rate_damping_body_nmspr"));
  }
  if (p.step_us < 100 || p.step_us > 20'000) {
    return MakeError(ErrorCode::kInvalidArgument, "vehicle: step_us outside [100, 20000]");
  }
  return Status::Ok();
}

Expected<VehicleModel> VehicleModel::Create(const VehicleParameters& params,
                                            const VehicleState& initial, TimeUs t0_us) {
  PALACE_RETURN_IF_ERROR(ValidateVehicleParameters(params));
  if (!initial.p_inertial_m.allFinite() || !initial.v_inertial_mps.allFinite() ||
      !initial.q_inertial_from_body.coeffs().allFinite() || !initial.omega_body_radps.allFinite() ||
      std::abs(initial.q_inertial_from_body.norm() - 1.0) > 1e-6) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "vehicle: initial state must be finite with a unit quaternion");
  }
  return VehicleModel(params, initial, t0_us);
}

Status VehicleModel::Step(const VehicleInputs& inputs, const Eigen::Vector3d& wind_inertial_mps) {
  if (!std::isfinite(inputs.thrust_n) || !inputs.torque_body_nm.allFinite() ||
      !wind_inertial_mps.allFinite()) {
    return MakeError(ErrorCode::kInvalidArgument, "vehicle: inputs and wind must be finite");
  }
  const double thrust_n = std::clamp(inputs.thrust_n, 0.0, m_params.max_thrust_n);
  const Eigen::Vector3d torque = inputs.torque_body_nm.cwiseMax(-m_params.max_torque_body_nm)
                                     .cwiseMin(m_params.max_torque_body_nm);
  const double h = static_cast<double>(m_params.step_us) * 1e-6;
  const VehicleVec13 x = VehiclePack(m_state);
  const VehicleVec13 k1 = VehicleDerivative(m_params, x, thrust_n, torque, wind_inertial_mps);
  const VehicleVec13 k2 =
      VehicleDerivative(m_params, x + 0.5 * h * k1, thrust_n, torque, wind_inertial_mps);
  const VehicleVec13 k3 =
      VehicleDerivative(m_params, x + 0.5 * h * k2, thrust_n, torque, wind_inertial_mps);
  const VehicleVec13 k4 =
      VehicleDerivative(m_params, x + h * k3, thrust_n, torque, wind_inertial_mps);
  m_state = VehicleUnpack(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  m_t_us += m_params.step_us;
  return Status::Ok();
}

Eigen::Matrix3d VehicleModel::R_inertial_from_body() const {
  return m_state.q_inertial_from_body.toRotationMatrix();
}

EulerAngles VehicleModel::attitude() const {
  return EulerFromRInertialFromBody(R_inertial_from_body());
}

}  // namespace palace::sim
