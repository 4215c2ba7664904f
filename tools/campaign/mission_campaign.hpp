// The whole-mission Monte Carlo campaign (docs/mission.md, "Campaigns"): per trial a fresh
// random lot, a start position and heading outside it, a landing heading, wind to 4.5 m/s with
// turbulence; the bundled mission's shape (take off, fly to the nominal landing point, land)
// flown by RunSimulatedMission in lock-step, and the outcome judged against the truth. A share
// of the lots has no safe site within the search radius, where the correct end is an abort.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "experiments.hpp"
#include "palace/core/expected.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/sim/lot_generator.hpp"
#include "palace/sim/wind.hpp"
#include "palace/sim_mission/mission_run.hpp"

namespace palace::campaign {

struct MissionCampaignOptions {
  int trials = 1;
  std::uint32_t seed = 1;
  Shard shard;
  std::string image_size = "640x480";  // the built-in rig's (palace_mission --image-size)
  double no_site_fraction = 0.05;      // share of lots with no safe site within the search radius
  double max_wind_mps = 4.5;           // steady wind, uniform in [0, max], any direction
  sim::TurbulenceLevel turbulence = sim::TurbulenceLevel::kModerate;
  double search_radius_m = 100;  // the plan's: abort past it (step 5)
  // The plan's other landing settings (the mission file's `landing:` fields), and the text
  // they were set from (campaign.json's "landing"; empty: the defaults).
  mission::LandingSettings landing;
  std::string landing_text;
  // Simulated, per mission: a 100 m search of a lot without a site takes ~3 400 s before its
  // abort, and the flight to the rally point follows.
  double timeout_s = 7200;
  // When set, missions leave reports_dir/trial_<t>/ (world.yaml, mission_report.json and .png,
  // as palace_mission --simulate writes them): those that did not end well (landed_safe or
  // aborted_correct), or all with reports_of_all.
  std::string reports_dir;
  bool reports_of_all = false;
  std::set<int> only;  // when not empty, only these trials run
};

// The draw of one trial (a function of the campaign seed and the trial number alone).
struct MissionTrialSetup {
  int trial = 0;
  std::uint32_t trial_seed = 0;  // TrialSeed(seed, "mission", trial)
  sim::LotOptions lot;
  bool safe_site_within_radius = true;  // the truth: the lot has safe ground the search reaches
  Eigen::Vector2d start_ne_m = Eigen::Vector2d::Zero();
  double start_yaw_rad = 0;
  Eigen::Vector2d landing_ne_m = Eigen::Vector2d::Zero();  // the nominal landing point
  double landing_yaw_rad = 0;
  Eigen::Vector2d wind_ne_mps = Eigen::Vector2d::Zero();
  std::uint32_t sim_seed = 0;  // wind gusts, sensor errors, image noise
};
MissionTrialSetup DrawMissionTrial(const MissionCampaignOptions& options, int trial);
// The mission the trial flies: take off at the start, fly at 15 m to the nominal point, land.
mission::MissionPlan MissionTrialPlan(const MissionCampaignOptions& options,
                                      const MissionTrialSetup& setup);

// Outcomes, judged in this order (docs/mission.md): error (the software failed), crashed
// (touched down before the final descent, or faster than 1.5 m/s), landed_hazard, lost (on
// vision the estimate drifted over 3 m from where it began against the truth, or the touchdown
// was over 3 m from the chosen site), landed_safe, aborted_correct / aborted_needless (no safe
// site within the radius, or one), timed_out. The drift, not the estimate's error: the
// estimates are in the navigation's frame of the site's picture, whose GPS error they keep
// (the site is placed in the same frame, so the touchdown is not off by it).
enum class MissionOutcome {
  kLandedSafe,
  kLandedHazard,
  kAbortedCorrect,
  kAbortedNeedless,
  kLost,
  kCrashed,
  kTimedOut,
  kError,
};
const char* MissionOutcomeName(MissionOutcome outcome);  // the summary's keys
Expected<MissionOutcome> ParseMissionOutcome(const std::string& name);
inline constexpr double kLostM = 3.0;
inline constexpr double kCrashSpeedMps = 1.5;

struct MissionTrialRecord {
  MissionTrialSetup setup;
  MissionOutcome outcome = MissionOutcome::kError;
  bool landed = false, aborted = false, timed_out = false, touchdown_hazard = false;
  std::string touchdown_phase;  // the phase the vehicle touched down from ("" if it did not)
  double touchdown_error_m = std::numeric_limits<double>::quiet_NaN();  // to the true site
  double touchdown_speed_mps = std::numeric_limits<double>::quiet_NaN();
  std::optional<double> touchdown_clearance_m;  // to the nearest hazard (0 on one; ≤ 8 m)
  Eigen::Vector2d touchdown_ne_m = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> site_ne_m, site_true_ne_m;
  std::optional<Eigen::Vector2d> site_px;  // in SLAD's left image (x, y)
  // The touchdown error's parts (MissionRunResult): the control's, and the navigation's at
  // touchdown and at the start of the final descent.
  std::optional<Eigen::Vector2d> touchdown_control_ne_m, touchdown_nav_error_ne_m,
      final_nav_error_ne_m;
  double estimate_error_max_m = std::numeric_limits<double>::quiet_NaN();  // horizontal
  double estimate_error_rms_m = std::numeric_limits<double>::quiet_NaN();
  double estimate_drift_max_m = std::numeric_limits<double>::quiet_NaN();  // from the first
  int pictures = 0;                                                        // SLAD answers
  double end_s = 0;                                                        // simulated
  std::map<std::string, double> phase_time_s;
  std::vector<std::string> last_events;  // the mission's last few decisions
  std::string failure;
  double wall_s = 0;
  std::string palace_build;
};

// The outcome of a finished run (the order above).
MissionOutcome ClassifyMission(const MissionTrialRecord& record);
// The record of a run (outcome classified).
MissionTrialRecord RecordOfRun(const MissionTrialSetup& setup,
                               const sim_mission::MissionRunResult& run);

// Generates the trial's lot and flies its mission. A lot or plan that cannot be built is an
// error returned; what happens in flight is in the record.
Expected<MissionTrialRecord> RunMissionTrial(const MissionCampaignOptions& options, int trial);

nlohmann::json ToJson(const MissionTrialRecord& record);
Expected<MissionTrialRecord> MissionRecordFromJson(const nlohmann::json& j);

// campaign.json: the options (kind "mission") that a merge checks shards against.
nlohmann::json CampaignJson(const MissionCampaignOptions& options);

// summary.json: "campaign" (the options, shard, sources, builds), the outcome counts under the
// keys trials, landed_safe, landed_hazard, aborted_correct, aborted_needless, lost, crashed,
// timed_out (and error), "with_safe_site" / "without_safe_site" (trials and the safe-landing /
// correct-abort rate), touchdown_error_m {count, median, p95, max, mean} over the landings,
// phase_time_s {phase: {trials, mean, median, max}}, mission_time_s, estimate_error_max_m, and
// wall_s (the only part that depends on the machine).
nlohmann::json SummariseMissions(const std::vector<MissionTrialRecord>& records,
                                 const nlohmann::json& campaign);
// The table printed to stdout.
std::string FormatMissionTable(const nlohmann::json& summary);

// trials.jsonl (sorted by trial), summary.json and mission_campaign.png in dir; the table.
Expected<std::string> WriteMissionOutputs(const std::filesystem::path& dir,
                                          std::vector<MissionTrialRecord> records,
                                          const nlohmann::json& campaign);

// Whether dir holds a mission campaign (its campaign.json says so).
bool IsMissionCampaignDir(const std::filesystem::path& dir);
struct MergedMissions {
  std::vector<MissionTrialRecord> records;  // sorted by trial
  nlohmann::json campaign;
  std::vector<std::string> warnings;  // trials missing
};
// Reads DIR/campaign.json and DIR/trials.jsonl of every folder; refuses folders of different
// campaigns (any option but the shard differs), malformed lines (file and line named) and a
// trial found twice.
Expected<MergedMissions> MergeMissionDirs(const std::vector<std::string>& dirs);

}  // namespace palace::campaign
