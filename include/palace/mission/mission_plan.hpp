// A mission (thesis §3.2): the waypoints the operator gives, the nominal landing point (the
// last waypoint, action LAND), the rally point of an abort, the autonomy level and the landing
// procedure's settings. Read from a YAML mission file (docs/mission.md, "Mission file"):
//
//   waypoints:                      # NED metres over ground at D = 0; height = −D
//     - {ne_m: [0, 0], height_m: 15}
//     - {ne_m: [-20, 10], height_m: 20, yaw_deg: -90, hover_s: 2, speed_mps: 3}
//     - {ne_m: [-13, 9], height_m: 20, land: true}
//   rally: {ne_m: [0, 0], height_m: 20}
//   autonomy: full                  # full | approve_site | approve_all
//   approval_timeout_s: 30          # 0: wait for the operator for ever
//   landing: {survey_height_m: 12, search_radius_m: 100, glide_step_m: 6}
//
// Errors name the file, the line and the field.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::mission {

enum class AutonomyLevel { kFull, kApproveSite, kApproveAll };
const char* AutonomyLevelName(AutonomyLevel level);

struct MissionWaypoint {
  int id = 0;                                                 // 1.. along the mission
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();     // NED, D < 0
  double yaw_rad = std::numeric_limits<double>::quiet_NaN();  // NaN: keep the heading
  double speed_mps = 0;                                       // 0: the vehicle's default
  double hover_s = 0;
  bool land = false;  // the last waypoint: begin the landing procedure here
};

// §3.3's settings, with the thesis's values as defaults.
struct LandingSettings {
  double survey_height_m = 12;           // the height SLAD judges the ground from (§4.1.3: 12 m)
  double search_radius_m = 100;          // abort past this distance from the nominal point (step 5)
  double glide_step_m = 6;               // steps 8–10: height lost per glide-slope step
  double final_glide_height_m = 3;       // steps 10–11: the last glide step's height; then LAND
  double constant_estimate_below_m = 3;  // step 11: no vision fixes below this height
  double high_review_m = 61;             // step 2: above this, step 3's spiral descent
  double descend_to_m = 30.5;            // … to this
  double spiral_radius_m = 15;           // step 3: the spiral round the nominal point
  double spiral_drop_per_turn_m = 20;    // … and the height it loses a turn
  double min_survey_height_m = 6;        // a "descend" answer below this is an abort
  double overlap = 0.10;                 // step 5(d): image overlap of the search spiral
  // Steps 8–10: at each glide height from reverify_min_height_m up (the view must still hold
  // the lander's footprint with a margin), SLAD judges the site again on a fresh pair while the
  // vehicle hovers on vision; unsafe, the tracker and MPE move to SLAD's new site without a jump,
  // or with none in view the descent is reversed (abort). docs/mission.md, steps 8–10: on by
  // default since a 200-mission campaign with it held every figure (3 sites left for new ones).
  bool reverify_glide_steps = true;
  double reverify_min_height_m = 5;
  // The clearance the site must still have on the closer look (the check measures the distance
  // to a seen hazard within base / 2 + margin only, so a value above that refuses every site
  // and moves to SLAD's new one if its own clearance reaches it); 0: SLAD's own margin.
  double reverify_min_clearance_m = 0;

  Status Validate() const;
};

struct MissionPlan {
  std::vector<MissionWaypoint> waypoints;  // the last one has land = true
  Eigen::Vector3d rally_p_inertial_m = Eigen::Vector3d(0, 0, -20);
  AutonomyLevel autonomy = AutonomyLevel::kFull;
  double approval_timeout_s = 30;  // step 1's review timeout; 0: wait for ever
  LandingSettings landing;

  // The nominal landing point (north, east): the LAND waypoint's.
  Eigen::Vector2d nominal_landing_ne_m() const;
  Status Validate() const;
};

Expected<MissionPlan> ParseMissionPlan(const std::string& yaml_text, const std::string& name);
Expected<MissionPlan> ReadMissionPlan(const std::string& path);
// Sets the landing fields named in text, a YAML map in the mission file's `landing:` form
// ("constant_estimate_below_m: 1.5, glide_step_m: 4"; the braces may be left out), over
// settings; errors name `name` and the field. On error settings is unchanged.
Status ParseLandingSettings(const std::string& text, const std::string& name,
                            LandingSettings* settings);

}  // namespace palace::mission
