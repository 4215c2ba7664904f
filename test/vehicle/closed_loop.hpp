// A closed loop for the vehicle tests: wind → vehicle ← flight controller, perfect navigation
// (the true state as the estimate), the touchdown detector's sonar and contact.
#pragma once

#include <gtest/gtest.h>

#include <optional>

#include "palace/sim/flight_controller.hpp"
#include "palace/sim/touchdown.hpp"
#include "palace/sim/vehicle_model.hpp"
#include "palace/sim/wind.hpp"

namespace palace::sim::testing {

inline World FlatWorld() {
  World w;
  w.name = "flat";
  return w;
}

struct ClosedLoop {
  VehicleModel vehicle;
  FlightController controller;
  WindModel wind;
  TouchdownDetector touchdown;
  std::optional<TouchdownReport> contact;

  static ClosedLoop Make(const World& world, const Eigen::Vector3d& p0_inertial_m,
                         const WindOptions& wind_options) {
    VehicleParameters params;
    VehicleState s0;
    s0.p_inertial_m = p0_inertial_m;
    WindOptions wo = wind_options;
    wo.step_us = params.step_us;
    auto vehicle = VehicleModel::Create(params, s0);
    auto controller = FlightController::Create(FlightControllerOptions{}, params);
    auto wind = WindModel::Create(wo);
    auto touchdown = TouchdownDetector::Create(world, TouchdownOptions{});
    EXPECT_TRUE(vehicle && controller && wind && touchdown);
    return {std::move(vehicle).value(), std::move(controller).value(), std::move(wind).value(),
            std::move(touchdown).value(), std::nullopt};
  }

  // One step; false once touched down (the vehicle is then frozen).
  bool Step() {
    if (contact) return false;
    const VehicleState& s = vehicle.state();
    const auto sonar = touchdown.SonarHeight(s);
    const double height_m = std::max(0.5, -s.p_inertial_m.z());
    EXPECT_TRUE(wind.Step(height_m, (s.v_inertial_mps - wind.wind_inertial_mps()).norm()).ok());
    NavigationEstimate nav{s.p_inertial_m, s.v_inertial_mps};
    auto u = controller.Step(nav, s.q_inertial_from_body, s.omega_body_radps, sonar);
    EXPECT_TRUE(u.has_value());
    EXPECT_TRUE(vehicle.Step(*u, wind.wind_inertial_mps()).ok());
    contact = touchdown.Check(vehicle.state(), vehicle.t_us());
    if (contact) controller.NotifyContact();
    return !contact;
  }
  int StepsPerSecond() const { return static_cast<int>(1'000'000 / vehicle.params().step_us); }
};

}  // namespace palace::sim::testing
