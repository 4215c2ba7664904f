// Rigid-body 6-DOF model of a Yamaha RMAX-class helicopter (thesis §3.1), for closed-loop flight
// in the simulator. Frames per docs/conventions.md: inertial NED, body x forward, y right, z down.
//
// Forces: gravity (+D), main-rotor thrust along −body z, translational drag on the air-relative
// velocity v_air = v − wind, per body axis linear + quadratic. Torques: the flight controller's
// body torques (the rotor's flapping response is folded into them: no rotor states), minus a
// linear rate damping. I ω̇ = τ − ω × I ω. Attitude is a unit quaternion internally.
// Integration: classical RK4 at a fixed step, inputs and wind held over the step; bit-identical
// for identical inputs (no randomness, no threads).
//
// Parameters (docs/flight_sim.md gives the reasoning): mass 94 kg (RMAX maximum take-off mass),
// diagonal inertia an assumption for the class (no identified figure used), drag from rotor
// translational damping and fuselage area.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::sim {

struct VehicleParameters {
  double mass_kg = 94.0;
  Eigen::Vector3d inertia_body_kgm2{10.0, 30.0, 25.0};  // Ixx, Iyy, Izz (assumed)
  double max_thrust_n = 2.0 * 94.0 * 9.80665;           // 2 g of thrust at full mass
  Eigen::Vector3d max_torque_body_nm{400.0, 600.0, 300.0};
  Eigen::Vector3d drag_linear_body_nspm{6.0, 8.0, 60.0};      // N per m/s (rotor damping)
  Eigen::Vector3d drag_quadratic_body_ns2pm2{0.6, 1.8, 2.0};  // N per (m/s)²: ½ ρ Cd A
  Eigen::Vector3d rate_damping_body_nmspr{20.0, 30.0, 20.0};  // N m per rad/s
  double gravity_mps2 = 9.80665;
  TimeUs step_us = 5'000;  // 200 Hz
};
// Every value finite and positive (step 100 µs – 20 ms); the message names the field.
Status ValidateVehicleParameters(const VehicleParameters& params);

// Plain doubles only, no padding (the quaternion is stored unaligned for that): two states
// compare with memcmp.
struct VehicleState {
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_inertial_mps = Eigen::Vector3d::Zero();
  Eigen::Quaternion<double, Eigen::DontAlign> q_inertial_from_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
};

struct VehicleInputs {
  double thrust_n = 0.0;                                     // along −body z, clamped [0, max]
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();  // clamped per axis to ±max
};

class VehicleModel {
 public:
  static Expected<VehicleModel> Create(const VehicleParameters& params, const VehicleState& initial,
                                       TimeUs t0_us = 0);

  // One fixed step of params.step_us. Non-finite inputs or wind are refused and leave the state
  // unchanged.
  Status Step(const VehicleInputs& inputs, const Eigen::Vector3d& wind_inertial_mps);
  // The ground's reaction before take-off (the model has none): the simulator puts the
  // vehicle back at rest where it stands.
  void SetState(const VehicleState& state) { m_state = state; }

  const VehicleState& state() const { return m_state; }
  const VehicleParameters& params() const { return m_params; }
  TimeUs t_us() const { return m_t_us; }
  EulerAngles attitude() const;
  VehiclePose pose() const { return {m_state.p_inertial_m, attitude()}; }
  Eigen::Matrix3d R_inertial_from_body() const;

 private:
  VehicleModel(const VehicleParameters& params, const VehicleState& initial, TimeUs t0_us)
      : m_params(params), m_state(initial), m_t_us(t0_us) {}
  VehicleParameters m_params;
  VehicleState m_state;
  TimeUs m_t_us = 0;
};

}  // namespace palace::sim
