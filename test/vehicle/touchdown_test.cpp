#include "palace/sim/touchdown.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop.hpp"
#include "palace/sim/object_ids.hpp"

namespace palace::sim {
namespace {

using testing::ClosedLoop;

// Lands from 12 m at (n, e); returns the report (fails the test when none within 120 s).
std::optional<TouchdownReport> LandAt(const World& world, const Eigen::Vector2d& ne,
                                      const WindOptions& wind) {
  auto loop = ClosedLoop::Make(world, {ne.x(), ne.y(), -12}, wind);
  EXPECT_TRUE(loop.controller.RequestLanding(ne, 0.0).ok());
  for (int i = 0; i < 120 * loop.StepsPerSecond() && loop.Step(); ++i) {
  }
  EXPECT_TRUE(loop.contact.has_value());
  EXPECT_EQ(loop.controller.mode(), FlightMode::kLanded);
  return loop.contact;
}

TEST(Touchdown, FlatGroundIsSoftAndSafe) {
  const auto r = LandAt(testing::FlatWorld(), {0, 0}, WindOptions{});
  ASSERT_TRUE(r);
  std::printf(
      "[vehicle] touchdown flat: t %.2f s, vertical speed %.3f m/s, D %.3f m, slope %.2f "
      "deg, roughness %.3f m, hazard %d\n",
      static_cast<double>(r->t_us) * 1e-6, r->vertical_speed_mps, r->pose.p_inertial_m.z(),
      RadToDeg(r->footprint_slope_rad), r->footprint_roughness_m, r->hazard ? 1 : 0);
  EXPECT_GT(r->vertical_speed_mps, 0.0);
  EXPECT_LT(r->vertical_speed_mps, 0.5);
  EXPECT_FALSE(r->hazard);
  EXPECT_EQ(r->highest_object_id, kGroundObject);
  EXPECT_NEAR(r->pose.p_inertial_m.z(), -0.9, 0.05);  // skids 0.9 m below the reference point
}

TEST(Touchdown, FlatGroundInLightTurbulenceIsSoft) {
  WindOptions wind;
  wind.level = TurbulenceLevel::kLight;
  wind.seed = 5;
  const auto r = LandAt(testing::FlatWorld(), {0, 0}, wind);
  ASSERT_TRUE(r);
  std::printf("[vehicle] touchdown flat, light turbulence: vertical speed %.3f m/s, hazard %d\n",
              r->vertical_speed_mps, r->hazard ? 1 : 0);
  // Vertical gusts (σ_w 0.77 m/s, L_w floored at 10 ft near the ground) push through the heave
  // damping faster than the velocity loop answers: softer than 1 m/s, not always below 0.5.
  EXPECT_LT(r->vertical_speed_mps, 1.0);
  EXPECT_FALSE(r->hazard);
}

TEST(Touchdown, LandingOnABoxReportsTheHazard) {
  World world = testing::FlatWorld();
  BoxSpec box;
  box.center_ne_m = {10, 5};
  box.size_m = {2.2, 1.6, 0.6};
  world.boxes.push_back(box);
  const auto r = LandAt(world, {10, 5}, WindOptions{});
  ASSERT_TRUE(r);
  std::printf(
      "[vehicle] touchdown on a 0.6 m box: vertical speed %.3f m/s, D %.3f m, roughness "
      "%.3f m, hazard %d\n",
      r->vertical_speed_mps, r->pose.p_inertial_m.z(), r->footprint_roughness_m, r->hazard ? 1 : 0);
  EXPECT_TRUE(r->hazard);
  EXPECT_EQ(r->highest_object_id, FirstObjectId(world, ObjectKind::kBox));
  EXPECT_NEAR(r->pose.p_inertial_m.z(), -1.5, 0.05);  // on the box top
  EXPECT_LT(r->vertical_speed_mps, 0.5);
}

TEST(Touchdown, SteepRampIsASlopeHazard) {
  World world = testing::FlatWorld();
  RampSpec ramp;
  ramp.center_ne_m = {0, 0};
  ramp.size_m = {8, 6};
  ramp.slope_rad = DegToRad(20.0);
  world.ramps.push_back(ramp);
  auto td = TouchdownDetector::Create(world, TouchdownOptions{});
  ASSERT_TRUE(td);
  VehicleState s;
  s.p_inertial_m = {0, 0, -3.0};
  // Lower the vehicle until a skid touches.
  std::optional<TouchdownReport> r;
  for (int i = 0; i < 1000 && !r; ++i) {
    s.p_inertial_m.z() += 0.005;
    r = td->Check(s, 0);
  }
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->hazard);
  EXPECT_NEAR(RadToDeg(r->footprint_slope_rad), 20.0, 1.0);
}

TEST(Touchdown, RefusesBadOptionsAndSeesNothingOffTheWorld) {
  TouchdownOptions o;
  o.ring_points = 1;
  EXPECT_FALSE(TouchdownDetector::Create(testing::FlatWorld(), o));
  auto td = TouchdownDetector::Create(testing::FlatWorld(), TouchdownOptions{});
  ASSERT_TRUE(td);
  VehicleState s;
  s.p_inertial_m = {1000, 0, -1};
  EXPECT_FALSE(td->SkidClearance(s));
  EXPECT_FALSE(td->Check(s, 0));
  s.p_inertial_m = {0, 0, -5};
  ASSERT_TRUE(td->SonarHeight(s));
  EXPECT_NEAR(*td->SonarHeight(s), 4.1, 1e-9);
}

}  // namespace
}  // namespace palace::sim
