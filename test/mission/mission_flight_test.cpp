// The bundled mission flown in the simulator in lock-step, as the main job flies it: take-off,
// waypoints, survey, SLAD, the switch to vision navigation, the glide-slope steps and touchdown
// — on a safe site, near the chosen one, the same to the bit for the same seed.
#include <gtest/gtest.h>

#include "palace/core/data_dir.hpp"
#include "palace/sim_mission/mission_run.hpp"

namespace palace::sim_mission {
namespace {

class MissionFlight : public ::testing::Test {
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
  static MissionRunResult Fly(std::uint32_t seed) {
    MissionRunOptions o;
    o.simulation.seed = seed;
    o.timeout_s = 400;
    auto r = RunSimulatedMission(*s_world, *s_plan, o);
    EXPECT_TRUE(r) << r.error().message;
    return r ? *r : MissionRunResult{};
  }
  static sim::World* s_world;
  static mission::MissionPlan* s_plan;
};
sim::World* MissionFlight::s_world = nullptr;
mission::MissionPlan* MissionFlight::s_plan = nullptr;

std::string Timeline(const MissionRunResult& r) {
  std::string s;
  for (const auto& [t, line] : r.events)
    s += "  " + std::to_string(t) + " s  " + line + "\n";
  return s;
}

TEST_F(MissionFlight, TheBundledMissionLandsSafelyNearItsSiteOnVisionTheSameEveryTime) {
  const MissionRunResult a = Fly(1);
  ASSERT_TRUE(a.failure.empty()) << a.failure << "\n" << Timeline(a);
  ASSERT_TRUE(a.landed) << Timeline(a);
  EXPECT_FALSE(a.touchdown_hazard) << Timeline(a);
  ASSERT_TRUE(a.site_inertial_m.has_value());
  // The requirement's median is 0.3 m; measured 0.12 m.
  EXPECT_LT(a.touchdown_error_m, 0.3) << Timeline(a);
  EXPECT_LT(a.touchdown_speed_mps, 1.0);
  ASSERT_FALSE(a.estimate_errors.empty()) << "no vision estimate was made";
  // The estimates carry the GPS error of the tracker's start (MPE places the landing point from
  // it, §2.3.2); what the vision adds is the drift from there.
  double worst = 0, worst_drift = 0;
  const EstimateError& first = a.estimate_errors.front();
  for (const EstimateError& e : a.estimate_errors) {
    worst = std::max(worst, e.horizontal_m);
    worst_drift =
        std::max(worst_drift, std::hypot(e.north_m - first.north_m, e.east_m - first.east_m));
  }
  EXPECT_LT(worst_drift, 0.3);  // measured 0.09 m

  EXPECT_EQ(a.vehicle_rejections, 0);
  std::printf(
      "[mission] touchdown %.3f m from the site, %.2f m/s, %zu estimates (worst %.3f m, "
      "drift %.3f m), %.1f s\n%s",
      a.touchdown_error_m, a.touchdown_speed_mps, a.estimate_errors.size(), worst, worst_drift,
      a.end_s, Timeline(a).c_str());
  const MissionRunResult b = Fly(1);
  EXPECT_EQ(a.touchdown_p_inertial_m, b.touchdown_p_inertial_m);  // to the bit
  EXPECT_EQ(a.end_s, b.end_s);
}

}  // namespace
}  // namespace palace::sim_mission
