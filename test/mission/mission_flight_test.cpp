// The bundled mission flown in the simulator in lock-step, as the main job flies it: take-off,
// waypoints, survey, SLAD, the switch to vision navigation, the glide-slope steps and touchdown
// — on a safe site, near the chosen one, the same to the bit for the same seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "bundled_mission.hpp"

namespace palace::sim_mission {
namespace {

class MissionFlight : public test::BundledMissionTest {
 protected:
  static MissionRunResult FlySeed(std::uint32_t seed) {
    MissionRunOptions o;
    o.simulation.seed = seed;
    o.timeout_s = 400;
    return Fly(o);
  }
};

// Step 3: flown at 80 m, above the 61 m rule, the landing begins with the rapid spiral descent
// to 30.5 m round the nominal point (15 m radius), then surveys from 12 m and lands as usual.
TEST_F(MissionFlight, AboveThe61MetreRuleItSpiralsDownBeforeTheSurveyAndLands) {
  mission::MissionPlan plan = *s_plan;
  for (mission::MissionWaypoint& w : plan.waypoints)
    w.p_inertial_m.z() = -80;
  MissionRunOptions o;
  o.simulation.seed = 1;
  o.timeout_s = 600;
  auto run = RunSimulatedMission(*s_world, plan, o);
  ASSERT_TRUE(run) << run.error().message;
  const MissionRunResult& r = *run;
  ASSERT_TRUE(HasEvent(r, "rapid spiral descent from")) << Timeline(r);
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard) << Timeline(r);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);
  double spiral_from = -1, spiral_to = -1;
  for (std::size_t i = 0; i + 1 < r.phases.size(); ++i)
    if (r.phases[i].second == "spiral") {
      spiral_from = r.phases[i].first;
      spiral_to = r.phases[i + 1].first;
      EXPECT_EQ(r.phases[i + 1].second, "survey_fly");
    }
  ASSERT_GT(spiral_to, spiral_from) << Timeline(r);
  // On the spiral: from 80 m down to 30.5 m, never far off its circle round the nominal point.
  const Eigen::Vector2d nominal = plan.nominal_landing_ne_m();
  double lowest = 1e9, farthest = 0;
  for (const Eigen::Vector4d& p : r.track) {
    if (p[0] < spiral_from + 5 || p[0] > spiral_to) continue;
    lowest = std::min(lowest, p[3]);
    farthest = std::max(farthest, (Eigen::Vector2d(p[1], p[2]) - nominal).norm());
  }
  EXPECT_GT(lowest, 27.0);
  EXPECT_LT(lowest, 34.0);
  EXPECT_LT(farthest, 20.0);
  std::printf(
      "[mission] spiral descent %.1f–%.1f s, lowest %.1f m, widest %.1f m; touchdown %.3f m\n",
      spiral_from, spiral_to, lowest, farthest, r.touchdown_error_m);
}

// Step 4: a LAND waypoint without a heading leaves it to the fuzzy optimisation; with no wind
// sent by the operator, the direction comes from the hover's tilt, and the landing faces it.
TEST_F(MissionFlight, WithoutAHeadingItLandsFacingTheWindItReadsFromTheHoverTilt) {
  mission::MissionPlan plan = *s_plan;
  plan.waypoints.back().yaw_rad = std::numeric_limits<double>::quiet_NaN();
  MissionRunOptions o;
  o.simulation.seed = 1;
  o.simulation.wind.steady_inertial_mps = Eigen::Vector3d(0, -4, 0);  // from the east
  o.timeout_s = 400;
  auto run = RunSimulatedMission(*s_world, plan, o);
  ASSERT_TRUE(run) << run.error().message;
  const MissionRunResult& r = *run;
  double heading_deg = NAN;
  for (const auto& [t, line] : r.events)
    if (line.find("step 4: landing heading") != std::string::npos)
      std::sscanf(line.c_str() + line.find("heading") + 8, "%lf", &heading_deg);
  ASSERT_TRUE(std::isfinite(heading_deg)) << Timeline(r);
  EXPECT_NEAR(heading_deg, 90, 20) << Timeline(r);  // the hover tilt's direction, ±20°
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard) << Timeline(r);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);
  std::printf("[mission] wind from 90 deg: landing heading %.0f deg, touchdown %.3f m\n",
              heading_deg, r.touchdown_error_m);
}

// Steps 8–10's re-verification (LandingSettings::reverify_glide_steps): from 6 m SLAD
// sees no hazard within the bundled site's footprint and margin (1.67 m: "1.6 m clear", the
// disk's radius); asked for more clearance than that, the mission moves to SLAD's new site
// without a jump in the estimates and lands there; asked for more than any site in view has,
// it reverses the descent.
TEST_F(MissionFlight, ASiteFoundUnsafeFromLowerDownIsLeftForANewOneOrTheDescentReversed) {
  auto fly = [&](double need_m) {
    mission::MissionPlan plan = *s_plan;
    plan.landing.reverify_glide_steps = true;
    plan.landing.reverify_min_clearance_m = need_m;
    MissionRunOptions o;
    o.simulation.seed = 1;
    o.timeout_s = 400;
    auto run = RunSimulatedMission(*s_world, plan, o);
    EXPECT_TRUE(run) << run.error().message;
    return run ? *run : MissionRunResult{};
  };
  const MissionRunResult clear = fly(0);
  EXPECT_TRUE(HasEvent(clear, "SLAD re-verified the site (1.6 m clear)")) << Timeline(clear);
  EXPECT_TRUE(clear.landed) << Timeline(clear);
  const MissionRunResult moved = fly(2.3);
  ASSERT_TRUE(HasEvent(moved, "the site is not safe (1.6 m clear); moving to the new site"))
      << Timeline(moved);
  ASSERT_TRUE(moved.landed) << Timeline(moved);
  EXPECT_FALSE(moved.touchdown_hazard) << Timeline(moved);
  // No jump: the estimates' error against the truth steps by at most a few centimetres from one
  // to the next, through the move too.
  double largest_step = 0;
  for (std::size_t i = 1; i < moved.estimate_errors.size(); ++i) {
    const EstimateError &a = moved.estimate_errors[i - 1], &b = moved.estimate_errors[i];
    largest_step = std::max(largest_step, std::hypot(b.north_m - a.north_m, b.east_m - a.east_m));
  }
  EXPECT_LT(largest_step, 0.15) << Timeline(moved);

  const MissionRunResult reversed = fly(6.0);
  EXPECT_TRUE(HasEvent(reversed, "and no other can be taken")) << Timeline(reversed);
  EXPECT_TRUE(HasEvent(reversed, "reversing the descent on vision")) << Timeline(reversed);
  EXPECT_FALSE(reversed.landed);
  EXPECT_TRUE(reversed.aborted) << Timeline(reversed);
  std::printf(
      "[mission] re-verification: moved to a new site (largest estimate step %.3f m), "
      "touchdown %.3f m; with none clear enough the descent reversed\n",
      largest_step, moved.touchdown_error_m);
}

TEST_F(MissionFlight, TheBundledMissionLandsSafelyNearItsSiteOnVisionTheSameEveryTime) {
  const MissionRunResult a = FlySeed(1);
  ASSERT_TRUE(a.failure.empty()) << a.failure << "\n" << Timeline(a);
  ASSERT_TRUE(a.landed) << Timeline(a);
  EXPECT_FALSE(a.touchdown_hazard) << Timeline(a);
  ASSERT_TRUE(a.site_inertial_m.has_value());
  // The requirement's median is 0.3 m; measured 0.11 m.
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
  const MissionRunResult b = FlySeed(1);
  EXPECT_EQ(a.touchdown_p_inertial_m, b.touchdown_p_inertial_m);  // to the bit
  EXPECT_EQ(a.end_s, b.end_s);
}

}  // namespace
}  // namespace palace::sim_mission

namespace palace::sim_mission {
namespace {

// §3.4: with the attitude 0.25 s late, the original system's MPE used the newest attitude and
// the hover on vision oscillated with growing roll (Fig. 3.12); palace's MPE takes the attitude
// at each image's exposure from the source-stamped history, and the same hover holds.
double RollRmsDeg(const MissionRunResult& r, double from_s, double to_s) {
  double sum = 0;
  int n = 0;
  for (const Eigen::Vector3d& a : r.attitude)
    if (a[0] >= from_s && a[0] < to_s) {
      sum += a[1] * a[1];
      ++n;
    }
  return n > 0 ? std::sqrt(sum / n) * 180.0 / 3.14159265358979 : std::nan("");
}

// When the vision navigation began (the site chosen).
double VisionStart(const MissionRunResult& r) {
  for (const auto& [t, line] : r.events)
    if (line.rfind("centre:", 0) == 0) return t;
  return std::nan("");
}

TEST_F(MissionFlight, LateAttitudeMakesTheVisionHoverOscillateOnlyWithoutTimeSync) {
  auto fly = [](bool synchronise) {
    MissionRunOptions o;
    o.simulation.seed = 2;
    o.simulation.latency.state_us = 250'000;  // thesis §3.4: the attitude 0.25 s late
    o.manager.vision_hover_s = 40;
    o.manager.mpe.synchronise = synchronise;
    o.timeout_s = 150;  // the synchronised run lands at about 110 s
    return Fly(o);
  };
  const MissionRunResult synced = fly(true), unsynced = fly(false);
  const double t0 = VisionStart(synced), u0 = VisionStart(unsynced);
  ASSERT_TRUE(std::isfinite(t0)) << Timeline(synced);
  ASSERT_TRUE(std::isfinite(u0)) << Timeline(unsynced);
  // On vision, 10–25 s and 25–40 s after the switch (the synchronised run hovers there); the
  // run without the cure oscillates within 5 s of the switch (measured 9.1° rms in its first 5 s,
  // 10.2° at 25–40 s) and never settles on its waypoint.
  const double synced_early = RollRmsDeg(synced, t0 + 10, t0 + 25),
               synced_late = RollRmsDeg(synced, t0 + 25, t0 + 40);
  const double unsynced_early = RollRmsDeg(unsynced, u0, u0 + 5),  // reported
      unsynced_late = RollRmsDeg(unsynced, u0 + 25, u0 + 40);
  std::printf(
      "[mission] on vision, attitude 0.25 s late: roll rms %.2f, %.2f deg with time sync; "
      "%.2f, %.2f deg without; landed %d / %d\n",
      synced_early, synced_late, unsynced_early, unsynced_late, synced.landed, unsynced.landed);
  EXPECT_TRUE(synced.landed) << Timeline(synced);
  EXPECT_FALSE(synced.touchdown_hazard);
  EXPECT_LT(synced_late, 1.0);
  // Without the cure the roll grows and the vehicle cannot settle on its waypoint.
  EXPECT_GT(unsynced_late, 3.0 * synced_late) << Timeline(unsynced);
  EXPECT_FALSE(unsynced.landed) << Timeline(unsynced);
}

}  // namespace
}  // namespace palace::sim_mission
