#include "palace/sim_bus/sim_bus.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "palace/sim_bus/waypoint_flier.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"

namespace palace::sim_bus {
namespace {

sim::World Flat() {
  sim::World w;
  w.name = "flat";
  return w;
}

sim::SimulationOptions NoCamera(std::uint32_t seed) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.camera_rate_hz = 0;
  o.wind.steady_inertial_mps = Eigen::Vector3d(2, 3, 0);
  o.wind.level = sim::TurbulenceLevel::kLight;
  return o;
}

std::vector<FlightWaypoint> Square() {
  auto plan = ParseFlightPlan(
      "north_m,east_m,down_m,yaw_deg,hover_s\n"
      "20,0,-12,0,2\n20,20,-12,90,0\n0,20,-12,180,0\n0,0,-12,270,3\n",
      "square");
  EXPECT_TRUE(plan);
  return plan ? *plan : std::vector<FlightWaypoint>{};
}

struct FlightRun {
  FlightResult result;
  std::string truth;
  std::int64_t steps = 0;
};

// palace_sim and palace_fly in one process on one memq:// LCM, lock-step.
FlightRun FlyOnMemq(std::uint32_t seed) {
  FlightRun run;
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  auto sim = sim::Simulation::Create(Flat(), NoCamera(seed));
  EXPECT_TRUE(sim);
  auto bus = SimBus::Create(&lcm, sim->get(), SimBusOptions{});
  EXPECT_TRUE(bus);
  auto flier = WaypointFlier::Create(&lcm, Square(), FlierOptions{});
  EXPECT_TRUE(flier);
  EXPECT_TRUE((*bus)->server().WaitForClients(1, 5'000'000).ok());
  std::ostringstream truth;
  sim::Simulation::WriteTruthHeader(truth);
  while (!(*flier)->finished() && (*sim)->t_us() < 400'000'000) {
    (*sim)->WriteTruthRow(truth);
    const Status st = (*bus)->RunStep();
    EXPECT_TRUE(st.ok()) << (st.ok() ? std::string() : st.error().message);
    if (!st.ok()) break;
    ++run.steps;
  }
  run.result = (*flier)->result();
  run.truth = truth.str();
  return run;
}

TEST(SimBus, LockstepOnMemqFliesTheSquareAndLandsDeterministically) {
  const FlightRun a = FlyOnMemq(9);
  ASSERT_TRUE(a.result.done) << a.result.failure << " (failed " << a.result.failed << ", legs "
                             << a.result.legs.size() << ", steps " << a.steps << ")";
  ASSERT_EQ(a.result.legs.size(), 5u);  // take-off and four waypoints
  for (const LegResult& leg : a.result.legs) {
    EXPECT_GE(leg.achieved_s, leg.requested_s) << "waypoint " << leg.waypoint_id;
    std::printf("[bus] waypoint %d: requested %.2f s, achieved %.2f s\n", leg.waypoint_id,
                leg.requested_s, leg.achieved_s);
  }
  ASSERT_TRUE(a.result.touchdown);
  EXPECT_FALSE(a.result.touchdown->touchdown_hazard);
  EXPECT_LT(a.result.touchdown->touchdown_speed_mps, 0.8);
  const FlightRun b = FlyOnMemq(9);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(a.truth == b.truth) << "the same seed gave another truth log";
  const FlightRun c = FlyOnMemq(10);
  EXPECT_NE(a.truth, c.truth);
}

struct StatusCatcher {
  std::optional<palace::vehicle_status_t> last;
  void Handle(const lcm::ReceiveBuffer*, const std::string&, const palace::vehicle_status_t* m) {
    last = *m;
  }
};

TEST(SimBus, MalformedAndBadRequestsAreRefusedWithAStatus) {
  lcm::LCM lcm("memq://");
  auto sim = sim::Simulation::Create(Flat(), NoCamera(1));
  ASSERT_TRUE(sim);
  auto bus = SimBus::Create(&lcm, sim->get(), SimBusOptions{});
  ASSERT_TRUE(bus);
  StatusCatcher catcher;
  lcm.subscribe("PALACE_VEHICLE_STATUS", &StatusCatcher::Handle, &catcher);
  const char garbage[] = "not an lcm message";
  lcm.publish("PALACE_VEHICLE_WAYPOINT", garbage, sizeof(garbage));
  palace::vehicle_waypoint_t below{};
  below.p_inertial_m[2] = 5.0;  // under the ground
  lcm.publish("PALACE_VEHICLE_WAYPOINT", &below);
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE((*bus)->RunStep().ok());
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_TRUE(catcher.last);
  EXPECT_EQ(catcher.last->rejected_count, 2);
  EXPECT_NE(catcher.last->last_rejection.find("below the ground"), std::string::npos)
      << catcher.last->last_rejection;
  EXPECT_EQ(catcher.last->mode, palace::vehicle_status_t::MODE_ON_GROUND);
  EXPECT_TRUE((*sim)->status().on_ground);
}

TEST(SimBus, AClientThatDoesNotAnswerIsNamedAfterTheTimeout) {
  lcm::LCM lcm("memq://");
  auto sim = sim::Simulation::Create(Flat(), NoCamera(1));
  ASSERT_TRUE(sim);
  SimBusOptions o;
  o.answer_timeout_us = 300'000;
  auto bus = SimBus::Create(&lcm, sim->get(), o);
  ASSERT_TRUE(bus);
  palace::sim_client_t reg{};
  reg.client_id = "silent";
  reg.action = palace::sim_client_t::ACTION_REGISTER;
  lcm.publish(bus::kSimClientChannel, &reg);
  ASSERT_TRUE((*bus)->server().WaitForClients(1, 2'000'000).ok());
  const Status st = (*bus)->RunStep();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ErrorCode::kTimeout);
  EXPECT_NE(st.error().message.find("silent"), std::string::npos) << st.error().message;
}

TEST(FlightPlan, BadLinesAreNamed) {
  auto few = ParseFlightPlan("1,2\n", "plan");
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message.find("plan line 1"), std::string::npos);
  auto nan = ParseFlightPlan("1,2,-3\n1,x,-3\n", "plan");
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("line 2: east_m 'x'"), std::string::npos)
      << nan.error().message;
  auto ground = ParseFlightPlan("1,2,3\n", "plan");
  ASSERT_FALSE(ground);
  EXPECT_NE(ground.error().message.find("down_m must be negative"), std::string::npos);
  EXPECT_FALSE(ParseFlightPlan("# nothing\n", "plan"));
  auto ok = ParseFlightPlan("# square\nnorth_m,east_m,down_m\n1,2,-3\n4,5,-6,90,2,3\n", "plan");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_NEAR((*ok)[1].yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ((*ok)[1].hover_s, 2);
  EXPECT_TRUE(std::isnan((*ok)[0].yaw_rad));
}

}  // namespace
}  // namespace palace::sim_bus
