// A whole simulated mission in one process: palace_sim's Simulation on a memq:// bus in
// lock-step with the mission manager's node (palace_mission's code, unchanged), from the
// ground to touchdown or abort, with the truth alongside: where the vehicle touched down, on
// what, against the chosen site, and the position estimate's error over the descent. The main
// job, the mission test and the mission campaign run it; palace_mission and palace_sim in
// separate processes on udpm:// fly the same code (scripts/fly.sh).
#pragma once

#include <string>
#include <vector>

#include "palace/mission/mission_node.hpp"
#include "palace/sim/simulation.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim_mission {

struct MissionRunOptions {
  sim::SimulationOptions simulation;  // rig: 320×240 built-in when empty
  mission::MissionManagerOptions manager;
  double timeout_s = 600;  // simulated
  bool verbose = false;
  std::string truth_csv;  // the simulation's truth log, if named
  // An LCM event log of every message on the run's bus (bus/log_recorder.hpp), each stamped at
  // its simulated time: the same seed writes the same log to the byte. It replays with
  // palace_mission --replay (mission/mission_replay.hpp) and lcm-logplayer. Empty: none.
  std::string lcm_log;
  // The operator's commands, each given at its simulated time (s), as palace_gcs would send
  // them; a refusal is an event ("command abort refused: ...").
  std::vector<std::pair<double, mission::Command>> commands;
  // An operator who answers each review (Phase::kReview: the autonomy levels' decisions)
  // review_answer_delay_s after it starts: with review_answers' commands in turn (approve or
  // reject), then approve. Negative delay: no such operator.
  double review_answer_delay_s = -1;
  std::vector<mission::Command> review_answers;
};

// A vision estimate against the truth at its exposure (estimate − truth).
struct EstimateError {
  double t_s = 0, height_m = 0, horizontal_m = 0, down_m = 0, north_m = 0, east_m = 0;
};

struct MissionRunResult {
  bool landed = false, aborted = false, timed_out = false;
  std::string failure;  // a fatal error of the run (empty: none)
  bool touchdown_hazard = false;
  Eigen::Vector3d touchdown_p_inertial_m = Eigen::Vector3d::Zero();
  double touchdown_speed_mps = 0;
  // The hazard clearance at touchdown: the distance from the touchdown point to the nearest
  // point where a lander centred would be on a hazard (landing_truth.hpp's distance to hazard;
  // 0 on a hazard), for the default 3 m lander; nullopt without a touchdown.
  std::optional<double> touchdown_clearance_m;
  std::optional<Eigen::Vector3d> site_inertial_m;       // as SLAD placed it (navigation frame)
  std::optional<Eigen::Vector3d> site_true_inertial_m;  // where that is on the ground (truth)
  std::optional<Eigen::Vector2d> site_px;  // the chosen site's pixel in SLAD's left image
  double touchdown_error_m = std::numeric_limits<double>::quiet_NaN();  // to the true site
  // The touchdown error's parts (north, east; touchdown − true site = control − navigation):
  // control: the navigation's touchdown position − the site (both in the navigation's frame);
  // navigation: its error at touchdown against its error at the site's picture (the frame's
  // own GPS error cancels), and the same at the start of the final descent (step 11), whose
  // difference is what the constant-estimate descent dead-reckoned.
  std::optional<Eigen::Vector2d> touchdown_control_ne_m, touchdown_nav_error_ne_m,
      final_nav_error_ne_m;
  double end_s = 0;
  std::vector<std::pair<double, std::string>> events;  // (simulated s, line)
  std::vector<std::pair<double, std::string>> phases;  // (entered at s, phase)
  std::vector<EstimateError> estimate_errors;          // each vision estimate against truth
  std::vector<Eigen::Vector4d> track;     // (t_s, N, E, height) every 0.5 s: the ground track
  std::vector<Eigen::Vector3d> attitude;  // (t_s, roll_rad, pitch_rad) every 0.1 s (truth)
  std::vector<mission::SiteAnswer> slad_decisions;  // every SLAD answer, with its picture
  mission::CycleTiming timing;
  std::int64_t vehicle_rejections = 0;
};

// plan: the mission; world: the lot. A failure to set the run up is an error; what happens in
// flight (abort, time-out, a hazard) is in the result.
Expected<MissionRunResult> RunSimulatedMission(const sim::World& world,
                                               const mission::MissionPlan& plan,
                                               const MissionRunOptions& options);

}  // namespace palace::sim_mission
