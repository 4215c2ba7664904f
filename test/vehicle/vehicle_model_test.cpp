#include "palace/sim/vehicle_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "closed_loop.hpp"

namespace palace::sim {
namespace {

TEST(VehicleModel, HoverThrustHoldsStillAndFreeFallFollowsGravity) {
  VehicleParameters p;
  VehicleState s0;
  s0.p_inertial_m = {0, 0, -12};
  auto v = VehicleModel::Create(p, s0);
  ASSERT_TRUE(v);
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(
        v->Step({p.mass_kg * p.gravity_mps2, Eigen::Vector3d::Zero()}, Eigen::Vector3d::Zero())
            .ok());
  }
  EXPECT_NEAR((v->state().p_inertial_m - s0.p_inertial_m).norm(), 0.0, 1e-9);
  EXPECT_EQ(v->t_us(), 1'000'000);
  auto fall = VehicleModel::Create(p, s0);
  ASSERT_TRUE(fall);
  VehicleParameters no_drag = p;
  no_drag.drag_linear_body_nspm.setZero();
  no_drag.drag_quadratic_body_ns2pm2.setZero();
  fall = VehicleModel::Create(no_drag, s0);
  for (int i = 0; i < 200; ++i)
    ASSERT_TRUE(fall->Step({}, Eigen::Vector3d::Zero()).ok());
  EXPECT_NEAR(fall->state().p_inertial_m.z(), -12.0 + 0.5 * p.gravity_mps2, 1e-9);
}

TEST(VehicleModel, WindDragsTheVehicleAlong) {
  VehicleParameters p;
  VehicleState s0;
  s0.p_inertial_m = {0, 0, -12};
  auto v = VehicleModel::Create(p, s0);
  ASSERT_TRUE(v);
  for (int i = 0; i < 2000; ++i) {
    ASSERT_TRUE(v->Step({p.mass_kg * p.gravity_mps2, Eigen::Vector3d::Zero()}, {0, 5, 0}).ok());
  }
  EXPECT_GT(v->state().v_inertial_mps.y(), 2.0);  // approaching the wind's speed
  EXPECT_LT(v->state().v_inertial_mps.y(), 5.0);
}

TEST(VehicleModel, RollTorqueRollsRightWingDown) {
  VehicleParameters p;
  auto v = VehicleModel::Create(p, VehicleState{});
  ASSERT_TRUE(v);
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE(v->Step({0, {50, 0, 0}}, Eigen::Vector3d::Zero()).ok());
  EXPECT_GT(v->attitude().roll_rad, 0.0);
  EXPECT_NEAR(v->attitude().pitch_rad, 0.0, 1e-12);
}

TEST(VehicleModel, RefusesBadInputsWithoutMoving) {
  VehicleParameters p;
  auto v = VehicleModel::Create(p, VehicleState{});
  ASSERT_TRUE(v);
  const VehicleState before = v->state();
  EXPECT_FALSE(v->Step({std::nan(""), Eigen::Vector3d::Zero()}, Eigen::Vector3d::Zero()).ok());
  EXPECT_FALSE(v->Step({}, Eigen::Vector3d(0, std::nan(""), 0)).ok());
  EXPECT_EQ(std::memcmp(&before, &v->state(), sizeof(VehicleState)), 0);
  EXPECT_EQ(v->t_us(), 0);
  p.mass_kg = -1;
  EXPECT_FALSE(VehicleModel::Create(p, VehicleState{}));
  VehicleState bad;
  bad.q_inertial_from_body.coeffs() << 0, 0, 0, 2;
  EXPECT_FALSE(VehicleModel::Create(VehicleParameters{}, bad));
}

// Same seed, same inputs: the same state to the bit after 60 s of moderate turbulence.
TEST(VehicleModel, SameSeedGivesBitIdenticalTrajectories) {
  WindOptions wind;
  wind.level = TurbulenceLevel::kModerate;
  wind.seed = 11;
  auto a = testing::ClosedLoop::Make(testing::FlatWorld(), {0, 0, -12}, wind);
  auto b = testing::ClosedLoop::Make(testing::FlatWorld(), {0, 0, -12}, wind);
  ASSERT_TRUE(a.controller.RequestWaypoint({5, 3, -10}, 0.5).ok());
  ASSERT_TRUE(b.controller.RequestWaypoint({5, 3, -10}, 0.5).ok());
  for (int i = 0; i < 60 * a.StepsPerSecond(); ++i) {
    a.Step();
    b.Step();
  }
  static_assert(sizeof(VehicleState) == 13 * sizeof(double), "no padding");
  EXPECT_EQ(std::memcmp(&a.vehicle.state(), &b.vehicle.state(), sizeof(VehicleState)), 0);
  wind.seed = 12;
  auto c = testing::ClosedLoop::Make(testing::FlatWorld(), {0, 0, -12}, wind);
  ASSERT_TRUE(c.controller.RequestWaypoint({5, 3, -10}, 0.5).ok());
  for (int i = 0; i < 60 * c.StepsPerSecond(); ++i)
    c.Step();
  EXPECT_NE(std::memcmp(&a.vehicle.state(), &c.vehicle.state(), sizeof(VehicleState)), 0);
}

}  // namespace
}  // namespace palace::sim
