// Mission files (docs/mission.md, "Mission file"): the bundled one reads; bad fields are named
// with their line.
#include "palace/mission/mission_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "palace/core/data_dir.hpp"
#include "palace/mission/spiral_descent.hpp"

namespace palace::mission {
namespace {

TEST(MissionPlan, TheBundledMissionReadsWithItsLandingPointLast) {
  auto dir = DataDir();
  ASSERT_TRUE(dir) << dir.error().message;
  auto plan = ReadMissionPlan((*dir / "missions" / "parking_lot.yaml").string());
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->waypoints.size(), 3u);
  EXPECT_TRUE(plan->waypoints.back().land);
  EXPECT_EQ(plan->nominal_landing_ne_m(), Eigen::Vector2d(-13, 9));
  EXPECT_DOUBLE_EQ(plan->waypoints[1].p_inertial_m.z(), -15);
  EXPECT_NEAR(plan->waypoints[1].yaw_rad, -3.14159265358979 / 2, 1e-12);
  EXPECT_EQ(plan->autonomy, AutonomyLevel::kFull);
  EXPECT_DOUBLE_EQ(plan->landing.survey_height_m, 12);
  EXPECT_EQ(plan->rally_p_inertial_m, Eigen::Vector3d(0, 0, -20));
}

struct BadCase {
  const char* text;
  const char* expected;  // in the message
};

TEST(MissionPlan, BadFieldsAreNamedWithTheirLine) {
  const BadCase cases[] = {
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15, land: true}\nautonomy: sometimes\n",
       "m.yaml:3: autonomy: must be full, approve_site or approve_all"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15}\n  - {ne_m: [1], height_m: 15, land: "
       "true}\n",
       "m.yaml:3: waypoints[1].ne_m: must be [north, east]"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: -4, land: true}\n",
       "waypoints[0].height_m: must be in"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15}\n", "the last waypoint must have land: true"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15, land: true, colour: red}\n",
       "waypoints[0].colour: unknown field"},
      {"waypoints: [\n", "m.yaml:"},
      {"landing: {survey_height_m: 12}\n", "waypoints: missing"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15, yaw_deg: .nan, land: true}\n",
       "waypoints[0].yaw_deg: must be in"},
      {"waypoints:\n  - {ne_m: [0, 0], height_m: 15, land: true}\nlanding: "
       "{final_glide_height_m: 3, constant_estimate_below_m: 4}\n",
       "the constant-estimate height must be at most the final glide height"},
  };
  for (const BadCase& c : cases) {
    auto plan = ParseMissionPlan(c.text, "m.yaml");
    ASSERT_FALSE(plan) << c.text;
    EXPECT_NE(plan.error().message.find(c.expected), std::string::npos)
        << plan.error().message << "\n  expected: " << c.expected;
  }
}

TEST(MissionPlan, LandingSettingsOverrideOnlyTheFieldsNamed) {
  LandingSettings s;
  ASSERT_TRUE(
      ParseLandingSettings("constant_estimate_below_m: 1.5, glide_step_m: 4", "--landing", &s));
  EXPECT_DOUBLE_EQ(s.constant_estimate_below_m, 1.5);
  EXPECT_DOUBLE_EQ(s.glide_step_m, 4);
  EXPECT_DOUBLE_EQ(s.survey_height_m, 12);  // untouched
  ASSERT_TRUE(ParseLandingSettings("{final_glide_height_m: 4}", "--landing", &s));
  EXPECT_DOUBLE_EQ(s.final_glide_height_m, 4);

  const LandingSettings before = s;
  for (const char* bad : {"colour: red", "glide_step_m: [", "constant_estimate_below_m: 9"}) {
    const Status st = ParseLandingSettings(bad, "--landing", &s);
    ASSERT_FALSE(st) << bad;
    EXPECT_NE(st.error().message.find("--landing"), std::string::npos) << st.error().message;
    EXPECT_DOUBLE_EQ(s.constant_estimate_below_m, before.constant_estimate_below_m) << bad;
  }
}

// Steps 8–10's re-verification: switched on and tuned from the landing map; a switch that is
// not a boolean is refused by name and leaves the settings as they were.
TEST(MissionPlan, TheReverificationIsSetFromTheLandingMap) {
  LandingSettings s;
  EXPECT_TRUE(s.reverify_glide_steps);  // the thesis's steps 8–10
  ASSERT_TRUE(ParseLandingSettings(
      "reverify_glide_steps: false, reverify_min_height_m: 8, reverify_min_clearance_m: 2",
      "--landing", &s));
  EXPECT_FALSE(s.reverify_glide_steps);
  EXPECT_DOUBLE_EQ(s.reverify_min_height_m, 8);
  EXPECT_DOUBLE_EQ(s.reverify_min_clearance_m, 2);
  for (const char* bad : {"reverify_glide_steps: perhaps", "reverify_min_clearance_m: -1"}) {
    const Status st = ParseLandingSettings(bad, "--landing", &s);
    ASSERT_FALSE(st) << bad;
    EXPECT_NE(st.error().message.find("landing.reverify_"), std::string::npos)
        << st.error().message;
    EXPECT_FALSE(s.reverify_glide_steps) << bad;
    EXPECT_DOUBLE_EQ(s.reverify_min_clearance_m, 2) << bad;
  }
}

// Step 3's settings: the 61 m rule, the spiral's end height, radius and drop per turn; an end
// height below the survey height or at the rule's is refused by name.
TEST(MissionPlan, TheSpiralDescentsSettingsReadAndAreChecked) {
  LandingSettings s;
  ASSERT_TRUE(ParseLandingSettings(
      "high_review_m: 50, descend_to_m: 25, spiral_radius_m: 10, spiral_drop_per_turn_m: 12",
      "--landing", &s));
  EXPECT_DOUBLE_EQ(s.high_review_m, 50);
  EXPECT_DOUBLE_EQ(s.descend_to_m, 25);
  EXPECT_DOUBLE_EQ(s.spiral_radius_m, 10);
  EXPECT_DOUBLE_EQ(s.spiral_drop_per_turn_m, 12);
  for (const char* bad : {"descend_to_m: 8", "descend_to_m: 61", "spiral_radius_m: 0"}) {
    LandingSettings t;
    const Status st = ParseLandingSettings(bad, "--landing", &t);
    ASSERT_FALSE(st) << bad;
    EXPECT_NE(st.error().message.find(std::string(bad).substr(0, 8)), std::string::npos)
        << st.error().message;
  }
}

TEST(SpiralDescent, EightWaypointsATurnOnTheCircleDownToItsEndHeight) {
  SpiralDescent d;
  d.centre_ne_m = Eigen::Vector2d(10, -5);
  d.ground_d_m = 0.5;
  d.from_height_m = 80;
  d.to_height_m = 30.5;
  d.radius_m = 15;
  d.drop_per_turn_m = 20;
  auto w = SpiralDescentWaypoints(d);
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_EQ(w->size(), 20u);  // 49.5 m at 2.5 m a waypoint
  double last_height = d.from_height_m;
  for (const Eigen::Vector3d& p : *w) {
    EXPECT_NEAR((p.head<2>() - d.centre_ne_m).norm(), 15.0, 1e-9);
    const double height = d.ground_d_m - p.z();
    EXPECT_LT(height, last_height);
    EXPECT_GE(height, d.to_height_m - 1e-9);
    last_height = height;
  }
  EXPECT_NEAR(d.ground_d_m - w->back().z(), 30.5, 1e-9);
  // Consecutive waypoints 45 degrees apart.
  const Eigen::Vector2d a = (*w)[0].head<2>() - d.centre_ne_m,
                        b = (*w)[1].head<2>() - d.centre_ne_m;
  EXPECT_NEAR(std::acos(a.dot(b) / (a.norm() * b.norm())), std::numbers::pi / 4, 1e-9);

  SpiralDescent low = d;
  low.from_height_m = 30;
  EXPECT_FALSE(SpiralDescentWaypoints(low));
  SpiralDescent bad = d;
  bad.radius_m = std::nan("");
  EXPECT_FALSE(SpiralDescentWaypoints(bad));
}

}  // namespace
}  // namespace palace::mission
