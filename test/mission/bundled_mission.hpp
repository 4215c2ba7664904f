// The bundled lot and mission (data/worlds/parking_lot.yaml, data/missions/parking_lot.yaml),
// loaded once per test suite, and what the mission tests print of a flight.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "palace/core/data_dir.hpp"
#include "palace/sim_mission/mission_run.hpp"

namespace palace::sim_mission::test {

class BundledMissionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = DataDir();
    ASSERT_TRUE(dir) << dir.error().message;
    auto world = sim::ReadWorld((*dir / "worlds" / "parking_lot.yaml").string());
    ASSERT_TRUE(world) << world.error().message;
    s_world = std::make_unique<sim::World>(std::move(*world));
    auto plan = mission::ReadMissionPlan((*dir / "missions" / "parking_lot.yaml").string());
    ASSERT_TRUE(plan) << plan.error().message;
    s_plan = std::make_unique<mission::MissionPlan>(*plan);
  }
  static void TearDownTestSuite() {
    s_world.reset();
    s_plan.reset();
  }
  // The bundled mission flown with these options (an error fails the test).
  static MissionRunResult Fly(const MissionRunOptions& options) {
    auto r = RunSimulatedMission(*s_world, *s_plan, options);
    EXPECT_TRUE(r) << r.error().message;
    return r ? *r : MissionRunResult{};
  }
  // One line per event: "  <t> s  <text>".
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
  static inline std::unique_ptr<sim::World> s_world;
  static inline std::unique_ptr<mission::MissionPlan> s_plan;
};

}  // namespace palace::sim_mission::test
