// Faults in flight (docs/mission.md, "Faults"), each injected into the bundled mission's glide on
// vision at 50 s (the switch to vision is at 46.4 s, the glide's last step at 55.9 s): a camera
// stall of 2 s is ridden out on dead reckoning; a laser drop-out or a stopped attitude stream
// longer than the 3 s fix gap is an abort on GPS to the rally point, with the reason named.
#include <gtest/gtest.h>

#include "palace/core/data_dir.hpp"
#include "palace/sim_mission/mission_run.hpp"

namespace palace::sim_mission {
namespace {

class MissionFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = DataDir();
    ASSERT_TRUE(dir) << dir.error().message;
    auto world = sim::ReadWorld((*dir / "worlds" / "parking_lot.yaml").string());
    ASSERT_TRUE(world) << world.error().message;
    s_world = new sim::World(std::move(*world));
    auto plan = mission::ReadMissionPlan((*dir / "missions" / "parking_lot.yaml").string());
    ASSERT_TRUE(plan) << plan.error().message;
    s_plan = new mission::MissionPlan(*plan);
  }
  static void TearDownTestSuite() {
    delete s_world;
    delete s_plan;
  }
  static MissionRunResult Fly(const sim::SensorFaults& faults) {
    MissionRunOptions o;
    o.simulation.seed = 1;
    o.simulation.faults = faults;
    o.timeout_s = 200;
    auto r = RunSimulatedMission(*s_world, *s_plan, o);
    EXPECT_TRUE(r) << r.error().message;
    return r ? *r : MissionRunResult{};
  }
  static std::string Timeline(const MissionRunResult& r) {
    std::string s;
    for (const auto& [t, line] : r.events)
      s += "  " + std::to_string(t) + " s  " + line + "\n";
    return s;
  }
  static bool HasEvent(const MissionRunResult& r, const std::string& text) {
    for (const auto& [t, line] : r.events)
      if (line.find(text) != std::string::npos) return true;
    return false;
  }
  static sim::World* s_world;
  static mission::MissionPlan* s_plan;
};
sim::World* MissionFaults::s_world = nullptr;
mission::MissionPlan* MissionFaults::s_plan = nullptr;

TEST_F(MissionFaults, ACameraStallOfTwoSecondsOnVisionIsRiddenOut) {
  sim::SensorFaults f;
  f.camera_stall = {50.0, 2.0};
  const MissionRunResult r = Fly(f);
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard);
  EXPECT_FALSE(HasEvent(r, "abort")) << Timeline(r);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);
}

TEST_F(MissionFaults, ALaserDropOutOnVisionAbortsToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.laser_dropout = {50.0, 8.0};
  const MissionRunResult r = Fly(f);
  EXPECT_FALSE(r.landed) << Timeline(r);
  ASSERT_TRUE(r.aborted) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no vision fix")) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no laser range")) << Timeline(r);
}

TEST_F(MissionFaults, AStoppedAttitudeStreamOnVisionAbortsToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.state_stall = {50.0, 8.0};
  const MissionRunResult r = Fly(f);
  EXPECT_FALSE(r.landed) << Timeline(r);
  ASSERT_TRUE(r.aborted) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no attitude")) << Timeline(r);
}

}  // namespace
}  // namespace palace::sim_mission
