#include "palace/sim/flight_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop.hpp"

namespace palace::sim {
namespace {

using testing::ClosedLoop;
using testing::FlatWorld;

struct HoldStats {
  double position_rms_m = 0, horizontal_rms_m = 0, vertical_rms_m = 0;
  double attitude_rms_rad = 0, max_tilt_rad = 0;
};

// Holds a hover at (0, 0, −12) m: settle for settle_s, then statistics over measure_s.
HoldStats HoverHold(const WindOptions& wind, double settle_s, double measure_s) {
  auto loop = ClosedLoop::Make(FlatWorld(), {0, 0, -12}, wind);
  const Eigen::Vector3d target(0, 0, -12);
  EXPECT_TRUE(loop.controller.RequestWaypoint(target, 0.0).ok());
  const int hz = loop.StepsPerSecond();
  for (int i = 0; i < static_cast<int>(settle_s * hz); ++i)
    loop.Step();
  HoldStats st;
  const int n = static_cast<int>(measure_s * hz);
  for (int i = 0; i < n; ++i) {
    loop.Step();
    const Eigen::Vector3d e = loop.vehicle.state().p_inertial_m - target;
    st.horizontal_rms_m += e.head<2>().squaredNorm();
    st.vertical_rms_m += e.z() * e.z();
    const EulerAngles a = loop.vehicle.attitude();
    st.attitude_rms_rad += a.roll_rad * a.roll_rad + a.pitch_rad * a.pitch_rad +
                           std::remainder(a.yaw_rad, 2 * kPi) * std::remainder(a.yaw_rad, 2 * kPi);
    st.max_tilt_rad =
        std::max(st.max_tilt_rad,
                 std::acos(std::clamp(loop.vehicle.R_inertial_from_body()(2, 2), -1.0, 1.0)));
  }
  st.position_rms_m = std::sqrt((st.horizontal_rms_m + st.vertical_rms_m) / n);
  st.horizontal_rms_m = std::sqrt(st.horizontal_rms_m / n);
  st.vertical_rms_m = std::sqrt(st.vertical_rms_m / n);
  st.attitude_rms_rad = std::sqrt(st.attitude_rms_rad / n);
  return st;
}

TEST(FlightController, HoverHoldsAt12mWithPerfectNavigation) {
  const HoldStats st = HoverHold(WindOptions{}, 10.0, 60.0);
  std::printf("[vehicle] hover 12 m, no wind: position RMS %.4f m, attitude RMS %.4f deg\n",
              st.position_rms_m, RadToDeg(st.attitude_rms_rad));
  EXPECT_LT(st.position_rms_m, 0.05);
}

TEST(FlightController, HoverInModerateTurbulence) {
  WindOptions wind;
  wind.level = TurbulenceLevel::kModerate;
  wind.seed = 3;
  const HoldStats st = HoverHold(wind, 20.0, 300.0);
  std::printf(
      "[vehicle] hover 12 m, moderate turbulence (seed 3, 300 s): position RMS %.3f m "
      "(horizontal %.3f, vertical %.3f), attitude RMS %.2f deg, max tilt %.1f deg\n",
      st.position_rms_m, st.horizontal_rms_m, st.vertical_rms_m, RadToDeg(st.attitude_rms_rad),
      RadToDeg(st.max_tilt_rad));
  EXPECT_GT(st.position_rms_m, 0.01);  // the gusts do move it
  EXPECT_LT(st.position_rms_m, 2.0);
  EXPECT_LT(st.attitude_rms_rad, DegToRad(10.0));
  EXPECT_LE(st.max_tilt_rad, DegToRad(30.5));
}

// A 20 m square at 12 m in a steady 5 m/s wind from the west (blowing east): every corner is
// achieved (0.5 m, 0.3 m/s) within 40 s, and the horizontal speed limit holds.
TEST(FlightController, SquareFlightInSteadyWindAchievesEveryWaypoint) {
  WindOptions wind;
  wind.steady_inertial_mps = {0, 5, 0};
  auto loop = ClosedLoop::Make(FlatWorld(), {0, 0, -12}, wind);
  const Eigen::Vector3d corners[4] = {{20, 0, -12}, {20, 20, -12}, {0, 20, -12}, {0, 0, -12}};
  const double yaws[4] = {0.0, kPi / 2, kPi, -kPi / 2};
  const int hz = loop.StepsPerSecond();
  double max_speed_mps = 0;
  for (int c = 0; c < 4; ++c) {
    ASSERT_TRUE(loop.controller.RequestWaypoint(corners[c], yaws[c]).ok());
    int steps = 0;
    while (!loop.controller.waypoint_achieved() && steps < 40 * hz) {
      loop.Step();
      ++steps;
      max_speed_mps = std::max(max_speed_mps, loop.vehicle.state().v_inertial_mps.head<2>().norm());
    }
    std::printf("[vehicle] square, 5 m/s wind: waypoint %d achieved after %.2f s\n", c,
                static_cast<double>(steps) / hz);
    EXPECT_TRUE(loop.controller.waypoint_achieved()) << c;
    EXPECT_LT((loop.vehicle.state().p_inertial_m - corners[c]).norm(), 0.5);
    EXPECT_LT(std::abs(std::remainder(loop.vehicle.attitude().yaw_rad - yaws[c], 2 * kPi)),
              DegToRad(5.0))
        << c;
  }
  std::printf("[vehicle] square: max horizontal speed %.2f m/s (limit 3)\n", max_speed_mps);
  EXPECT_LT(max_speed_mps, 3.3);
}

TEST(FlightController, RefusesBadRequestsWithoutJumping) {
  auto loop = ClosedLoop::Make(FlatWorld(), {0, 0, -12}, WindOptions{});
  ASSERT_TRUE(loop.controller.RequestWaypoint({1, 1, -12}, 0.0).ok());
  EXPECT_FALSE(loop.controller.RequestWaypoint({std::nan(""), 0, -12}, 0.0).ok());
  EXPECT_FALSE(loop.controller.RequestWaypoint({0, 0, -12}, std::nan("")).ok());
  EXPECT_FALSE(loop.controller.RequestWaypoint({0, 0, 1}, 0.0).ok());
  EXPECT_FALSE(loop.controller.RequestWaypoint({0, 0, 0}, 0.0).ok());
  EXPECT_FALSE(loop.controller.RequestLanding({std::nan(""), 0}, 0.0).ok());
  EXPECT_EQ(loop.controller.target_inertial_m(), Eigen::Vector3d(1, 1, -12));
  EXPECT_EQ(loop.controller.mode(), FlightMode::kWaypoint);
  for (int i = 0; i < 30 * loop.StepsPerSecond(); ++i)
    loop.Step();
  EXPECT_LT((loop.vehicle.state().p_inertial_m - Eigen::Vector3d(1, 1, -12)).norm(), 0.05);
  NavigationEstimate nan_nav;
  nan_nav.p_inertial_m.x() = std::nan("");
  EXPECT_FALSE(loop.controller.Step(nan_nav, Eigen::Quaterniond::Identity(),
                                    Eigen::Vector3d::Zero(), std::nullopt));
  FlightControllerOptions o;
  o.max_horizontal_speed_mps = 12;
  EXPECT_FALSE(FlightController::Create(o, VehicleParameters{}));
}

}  // namespace
}  // namespace palace::sim
