#include "mission_campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "build_info.hpp"
#include "cli.hpp"
#include "mission/mission_report.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "sim_args.hpp"

namespace palace::campaign {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kCruiseHeightM = 15;  // the flight to the nominal point (the bundled mission's)
constexpr double kRallyHeightM = 20;

constexpr MissionOutcome kOutcomes[] = {
    MissionOutcome::kLandedSafe,     MissionOutcome::kLandedHazard,
    MissionOutcome::kAbortedCorrect, MissionOutcome::kAbortedNeedless,
    MissionOutcome::kLost,           MissionOutcome::kCrashed,
    MissionOutcome::kTimedOut,       MissionOutcome::kError};

// A point whose larger coordinate magnitude (distance from the square field's centre, in the
// field's own metric) lies in [lo, hi]: outside a square field of half side < lo, on the
// ground that reaches past it.
Eigen::Vector2d OnSquareRing(SplitMix* rng, double lo, double hi) {
  const double r = rng->Uniform(lo, hi);
  const double along = rng->Uniform(-r, r);
  const int side = static_cast<int>(rng->Uniform(0, 4));
  switch (side) {
    case 0:
      return {r, along};
    case 1:
      return {-r, along};
    case 2:
      return {along, r};
    default:
      return {along, -r};
  }
}

double Finite(const json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
json Number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
json NorthEast(const Eigen::Vector2d& v) {
  return json::array({v.x(), v.y()});
}
json NorthEast(const std::optional<Eigen::Vector2d>& v) {
  return v ? NorthEast(*v) : json(nullptr);
}
Eigen::Vector2d NorthEastOf(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>()};
}
std::optional<Eigen::Vector2d> OptionalNorthEast(const json& j) {
  if (j.is_null()) return std::nullopt;
  return NorthEastOf(j);
}

json Distribution(std::vector<double> v) {
  if (v.empty())
    return {
        {"count", 0}, {"median", nullptr}, {"p95", nullptr}, {"max", nullptr}, {"mean", nullptr}};
  double sum = 0;
  for (double x : v)
    sum += x;
  return {{"count", v.size()},
          {"median", tools::Percentile(v, 0.5)},
          {"p95", tools::Percentile(v, 0.95)},
          {"max", *std::max_element(v.begin(), v.end())},
          {"mean", sum / static_cast<double>(v.size())}};
}

}  // namespace

const char* MissionOutcomeName(MissionOutcome outcome) {
  switch (outcome) {
    case MissionOutcome::kLandedSafe:
      return "landed_safe";
    case MissionOutcome::kLandedHazard:
      return "landed_hazard";
    case MissionOutcome::kAbortedCorrect:
      return "aborted_correct";
    case MissionOutcome::kAbortedNeedless:
      return "aborted_needless";
    case MissionOutcome::kLost:
      return "lost";
    case MissionOutcome::kCrashed:
      return "crashed";
    case MissionOutcome::kTimedOut:
      return "timed_out";
    case MissionOutcome::kError:
      return "error";
  }
  return "error";
}

Expected<MissionOutcome> ParseMissionOutcome(const std::string& name) {
  for (MissionOutcome o : kOutcomes)
    if (name == MissionOutcomeName(o)) return o;
  return MakeError(ErrorCode::kInvalidArgument, "unknown mission outcome '" + name + "'");
}

MissionTrialSetup DrawMissionTrial(const MissionCampaignOptions& options, int trial) {
  MissionTrialSetup s;
  s.trial = trial;
  s.trial_seed = TrialSeed(options.seed, "mission", trial);
  SplitMix rng(s.trial_seed);
  const bool no_site = rng.Uniform(0, 1) < options.no_site_fraction;
  s.lot.seed = static_cast<std::uint32_t>(rng.Next() >> 32);
  s.lot.lighting_level = rng.Uniform(0.6, 1.0);
  s.lot.car_fraction = rng.Uniform(0.5, 0.9);
  double start_lo = 0, start_hi = 0;
  if (no_site) {
    // An obstacle field that reaches past the search radius on every side of the nominal
    // point: nothing safe within it (the aisles, 1.3 m, are narrower than the 3 m base).
    s.lot.safe_areas = 0;
    s.lot.field_size_m = 2 * (options.search_radius_m + 20);
    s.landing_ne_m = Eigen::Vector2d(rng.Uniform(-10, 10), rng.Uniform(-10, 10));
    s.safe_site_within_radius = false;
  } else {
    s.lot.safe_areas = 1 + static_cast<int>(rng.Uniform(0, 3));
    s.lot.field_size_m = 90;
    s.lot.placement_radius_m = 8;
    s.landing_ne_m = Eigen::Vector2d(rng.Uniform(-15, 15), rng.Uniform(-15, 15));
    s.safe_site_within_radius = true;
  }
  s.lot.view_center_ne_m = s.landing_ne_m;
  // The take-off point: on the open ground around the field (it reaches 30 m past it).
  start_lo = s.lot.field_size_m / 2 + 5;
  start_hi = s.lot.field_size_m / 2 + 25;
  s.start_ne_m = OnSquareRing(&rng, start_lo, start_hi);
  s.start_yaw_rad = rng.Uniform(-kPi, kPi);
  s.landing_yaw_rad = rng.Uniform(-kPi, kPi);
  const double wind = rng.Uniform(0, options.max_wind_mps), towards = rng.Uniform(-kPi, kPi);
  s.wind_ne_mps = wind * Eigen::Vector2d(std::cos(towards), std::sin(towards));
  s.sim_seed = static_cast<std::uint32_t>(rng.Next() >> 32);
  return s;
}

mission::MissionPlan MissionTrialPlan(const MissionCampaignOptions& options,
                                      const MissionTrialSetup& setup) {
  mission::MissionPlan plan;
  mission::MissionWaypoint climb;
  climb.id = 1;
  climb.p_inertial_m = Eigen::Vector3d(setup.start_ne_m.x(), setup.start_ne_m.y(), -kCruiseHeightM);
  climb.yaw_rad = setup.start_yaw_rad;
  mission::MissionWaypoint land;
  land.id = 2;
  land.p_inertial_m =
      Eigen::Vector3d(setup.landing_ne_m.x(), setup.landing_ne_m.y(), -kCruiseHeightM);
  land.yaw_rad = setup.landing_yaw_rad;
  land.land = true;
  plan.waypoints = {climb, land};
  plan.rally_p_inertial_m =
      Eigen::Vector3d(setup.start_ne_m.x(), setup.start_ne_m.y(), -kRallyHeightM);
  plan.autonomy = mission::AutonomyLevel::kFull;
  plan.landing = options.landing;
  plan.landing.search_radius_m = options.search_radius_m;
  return plan;
}

MissionOutcome ClassifyMission(const MissionTrialRecord& r) {
  if (!r.failure.empty()) return MissionOutcome::kError;
  if (r.landed && (r.touchdown_phase != "final" || r.touchdown_speed_mps > kCrashSpeedMps))
    return MissionOutcome::kCrashed;
  if (r.landed && r.touchdown_hazard) return MissionOutcome::kLandedHazard;
  const bool estimate_lost =
      std::isfinite(r.estimate_drift_max_m) && r.estimate_drift_max_m > kLostM;
  if (estimate_lost || (r.landed && !(r.touchdown_error_m <= kLostM))) return MissionOutcome::kLost;
  if (r.landed) return MissionOutcome::kLandedSafe;
  if (r.aborted)
    return r.setup.safe_site_within_radius ? MissionOutcome::kAbortedNeedless
                                           : MissionOutcome::kAbortedCorrect;
  return MissionOutcome::kTimedOut;
}

MissionTrialRecord RecordOfRun(const MissionTrialSetup& setup,
                               const sim_mission::MissionRunResult& run) {
  MissionTrialRecord r;
  r.setup = setup;
  r.landed = run.landed;
  r.aborted = run.aborted;
  r.timed_out = run.timed_out;
  r.failure = run.failure;
  r.touchdown_hazard = run.touchdown_hazard;
  r.end_s = run.end_s;
  if (run.landed) {
    r.touchdown_error_m = run.touchdown_error_m;
    r.touchdown_speed_mps = run.touchdown_speed_mps;
    r.touchdown_ne_m = run.touchdown_p_inertial_m.head<2>();
    // The phase the vehicle came down from: the one before "landed".
    for (std::size_t i = run.phases.size(); i-- > 0;)
      if (run.phases[i].second != "landed") {
        r.touchdown_phase = run.phases[i].second;
        break;
      }
  }
  if (run.site_inertial_m) r.site_ne_m = run.site_inertial_m->head<2>();
  if (run.site_true_inertial_m) r.site_true_ne_m = run.site_true_inertial_m->head<2>();
  r.site_px = run.site_px;
  r.touchdown_clearance_m = run.touchdown_clearance_m;
  r.touchdown_control_ne_m = run.touchdown_control_ne_m;
  r.touchdown_nav_error_ne_m = run.touchdown_nav_error_ne_m;
  r.final_nav_error_ne_m = run.final_nav_error_ne_m;
  if (!run.estimate_errors.empty()) {
    const tools::EstimateErrorStats e = tools::SummariseEstimateErrors(run.estimate_errors);
    r.estimate_error_max_m = e.horizontal_max_m;
    r.estimate_error_rms_m = e.horizontal_rms_m;
    r.estimate_drift_max_m = e.drift_max_m;
  }
  for (std::size_t i = 0; i < run.phases.size(); ++i) {
    const double until = i + 1 < run.phases.size() ? run.phases[i + 1].first : run.end_s;
    r.phase_time_s[run.phases[i].second] += until - run.phases[i].first;
    if (run.phases[i].second == "analysing") ++r.pictures;
  }
  const std::size_t keep = std::min<std::size_t>(run.events.size(), 4);
  for (std::size_t i = run.events.size() - keep; i < run.events.size(); ++i)
    r.last_events.push_back(run.events[i].second);
  r.outcome = ClassifyMission(r);
  return r;
}

Expected<MissionTrialRecord> RunMissionTrial(const MissionCampaignOptions& options, int trial) {
  const auto t0 = std::chrono::steady_clock::now();
  const MissionTrialSetup setup = DrawMissionTrial(options, trial);
  auto lot = sim::GenerateParkingLot(setup.lot);
  if (!lot) return lot.error().WithContext("trial " + std::to_string(trial) + ": lot");
  const mission::MissionPlan plan = MissionTrialPlan(options, setup);
  if (Status st = plan.Validate(); !st)
    return st.error().WithContext("trial " + std::to_string(trial) + ": plan");
  sim_mission::MissionRunOptions o;
  o.simulation.seed = setup.sim_seed;
  auto rig = tools::ParseImageSize(options.image_size);
  if (!rig) return rig.error();
  o.simulation.rig = *rig;
  o.simulation.start_ne_m = setup.start_ne_m;
  o.simulation.start_yaw_rad = setup.start_yaw_rad;
  o.simulation.wind.steady_inertial_mps =
      Eigen::Vector3d(setup.wind_ne_mps.x(), setup.wind_ne_mps.y(), 0);
  o.simulation.wind.level = options.turbulence;
  o.timeout_s = options.timeout_s;
  auto run = sim_mission::RunSimulatedMission(lot->world, plan, o);
  if (!run) return run.error().WithContext("trial " + std::to_string(trial));
  MissionTrialRecord r = RecordOfRun(setup, *run);
  r.palace_build = tools::BuildVersion();
  const bool good =
      r.outcome == MissionOutcome::kLandedSafe || r.outcome == MissionOutcome::kAbortedCorrect;
  if (!options.reports_dir.empty() && (options.reports_of_all || !good)) {
    const fs::path dir = fs::path(options.reports_dir) / ("trial_" + std::to_string(trial));
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
      return MakeError(ErrorCode::kIoError,
                       dir.string() + ": cannot create (" + ec.message() + ")");
    std::ofstream world_file(dir / "world.yaml");
    world_file << sim::ToYaml(lot->world);
    if (!world_file)
      return MakeError(ErrorCode::kIoError, (dir / "world.yaml").string() + ": write failed");
    json report = tools::MissionReportJson(*run, plan);
    report["trial"] = ToJson(r);
    PALACE_RETURN_IF_ERROR(tools::WriteJsonFile(dir / "mission_report.json", report));
    PALACE_RETURN_IF_ERROR(
        tools::WriteMissionReportPng(dir / "mission_report.png", lot->world, *run, plan));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

json ToJson(const MissionTrialRecord& r) {
  const MissionTrialSetup& s = r.setup;
  json phases = json::object();
  for (const auto& [name, t] : r.phase_time_s)
    phases[name] = t;
  return {
      {"kind", "mission"},
      {"trial", s.trial},
      {"seed", s.trial_seed},
      {"outcome", MissionOutcomeName(r.outcome)},
      {"lot",
       {{"seed", s.lot.seed},
        {"safe_areas", s.lot.safe_areas},
        {"field_m", s.lot.field_size_m},
        {"spacing_m", s.lot.obstacle_spacing_m},
        {"placement_radius_m", s.lot.placement_radius_m},
        {"car_fraction", s.lot.car_fraction},
        {"lighting", s.lot.lighting_level}}},
      {"safe_site_within_radius", s.safe_site_within_radius},
      {"start_ne_m", NorthEast(s.start_ne_m)},
      {"start_yaw_deg", s.start_yaw_rad * 180 / kPi},
      {"landing_ne_m", NorthEast(s.landing_ne_m)},
      {"landing_yaw_deg", s.landing_yaw_rad * 180 / kPi},
      {"wind_ne_mps", NorthEast(s.wind_ne_mps)},
      {"sim_seed", s.sim_seed},
      {"landed", r.landed},
      {"aborted", r.aborted},
      {"timed_out", r.timed_out},
      {"touchdown_hazard", r.touchdown_hazard},
      {"touchdown_phase", r.touchdown_phase},
      {"touchdown_error_m", Number(r.touchdown_error_m)},
      {"touchdown_speed_mps", Number(r.touchdown_speed_mps)},
      {"touchdown_ne_m", r.landed ? NorthEast(r.touchdown_ne_m) : json(nullptr)},
      {"site_ne_m", NorthEast(r.site_ne_m)},
      {"site_true_ne_m", NorthEast(r.site_true_ne_m)},
      {"site_px", NorthEast(r.site_px)},
      {"touchdown_clearance_m",
       r.touchdown_clearance_m ? json(*r.touchdown_clearance_m) : json(nullptr)},
      {"touchdown_control_ne_m", NorthEast(r.touchdown_control_ne_m)},
      {"touchdown_nav_error_ne_m", NorthEast(r.touchdown_nav_error_ne_m)},
      {"final_nav_error_ne_m", NorthEast(r.final_nav_error_ne_m)},
      {"estimate_error_max_m", Number(r.estimate_error_max_m)},
      {"estimate_error_rms_m", Number(r.estimate_error_rms_m)},
      {"estimate_drift_max_m", Number(r.estimate_drift_max_m)},
      {"pictures", r.pictures},
      {"end_s", r.end_s},
      {"phase_time_s", phases},
      {"last_events", r.last_events},
      {"failure", r.failure},
      {"wall_s", r.wall_s},
      {"palace_build", r.palace_build},
  };
}

Expected<MissionTrialRecord> MissionRecordFromJson(const json& j) {
  try {
    if (j.value("kind", "") != "mission")
      return MakeError(ErrorCode::kInvalidArgument,
                       "not a mission trial (kind is not \"mission\")");
    MissionTrialRecord r;
    MissionTrialSetup& s = r.setup;
    s.trial = j.at("trial").get<int>();
    s.trial_seed = j.at("seed").get<std::uint32_t>();
    const json& lot = j.at("lot");
    s.lot.seed = lot.at("seed").get<std::uint32_t>();
    s.lot.safe_areas = lot.at("safe_areas").get<int>();
    s.lot.field_size_m = lot.at("field_m").get<double>();
    s.lot.obstacle_spacing_m = lot.at("spacing_m").get<double>();
    s.lot.placement_radius_m = lot.at("placement_radius_m").get<double>();
    s.lot.car_fraction = lot.at("car_fraction").get<double>();
    s.lot.lighting_level = lot.at("lighting").get<double>();
    s.safe_site_within_radius = j.at("safe_site_within_radius").get<bool>();
    s.start_ne_m = NorthEastOf(j.at("start_ne_m"));
    s.start_yaw_rad = j.at("start_yaw_deg").get<double>() * kPi / 180;
    s.landing_ne_m = NorthEastOf(j.at("landing_ne_m"));
    s.lot.view_center_ne_m = s.landing_ne_m;
    s.landing_yaw_rad = j.at("landing_yaw_deg").get<double>() * kPi / 180;
    s.wind_ne_mps = NorthEastOf(j.at("wind_ne_mps"));
    s.sim_seed = j.at("sim_seed").get<std::uint32_t>();
    auto outcome = ParseMissionOutcome(j.at("outcome").get<std::string>());
    if (!outcome) return outcome.error();
    r.outcome = *outcome;
    r.landed = j.at("landed").get<bool>();
    r.aborted = j.at("aborted").get<bool>();
    r.timed_out = j.at("timed_out").get<bool>();
    r.touchdown_hazard = j.at("touchdown_hazard").get<bool>();
    r.touchdown_phase = j.at("touchdown_phase").get<std::string>();
    r.touchdown_error_m = Finite(j.at("touchdown_error_m"));
    r.touchdown_speed_mps = Finite(j.at("touchdown_speed_mps"));
    if (r.landed) r.touchdown_ne_m = NorthEastOf(j.at("touchdown_ne_m"));
    r.site_ne_m = OptionalNorthEast(j.at("site_ne_m"));
    r.site_true_ne_m = OptionalNorthEast(j.at("site_true_ne_m"));
    // Added after the first campaigns: absent from their records.
    if (j.contains("touchdown_control_ne_m")) {
      r.site_px = OptionalNorthEast(j.at("site_px"));
      if (const json& c = j.at("touchdown_clearance_m"); c.is_number())
        r.touchdown_clearance_m = c.get<double>();
      r.touchdown_control_ne_m = OptionalNorthEast(j.at("touchdown_control_ne_m"));
      r.touchdown_nav_error_ne_m = OptionalNorthEast(j.at("touchdown_nav_error_ne_m"));
      r.final_nav_error_ne_m = OptionalNorthEast(j.at("final_nav_error_ne_m"));
    }
    r.estimate_error_max_m = Finite(j.at("estimate_error_max_m"));
    r.estimate_error_rms_m = Finite(j.at("estimate_error_rms_m"));
    r.estimate_drift_max_m = Finite(j.at("estimate_drift_max_m"));
    r.pictures = j.at("pictures").get<int>();
    r.end_s = j.at("end_s").get<double>();
    for (const auto& [name, t] : j.at("phase_time_s").items())
      r.phase_time_s[name] = t.get<double>();
    r.last_events = j.at("last_events").get<std::vector<std::string>>();
    r.failure = j.at("failure").get<std::string>();
    r.wall_s = j.at("wall_s").get<double>();
    r.palace_build = j.at("palace_build").get<std::string>();
    return r;
  } catch (const json::exception& e) {
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string("malformed mission trial: ") + e.what());
  }
}

json CampaignJson(const MissionCampaignOptions& o) {
  return {{"kind", "mission"},
          {"seed", o.seed},
          {"trials", o.trials},
          {"image_size", o.image_size},
          {"no_site_fraction", o.no_site_fraction},
          {"max_wind_mps", o.max_wind_mps},
          {"turbulence", sim::TurbulenceLevelName(o.turbulence)},
          {"search_radius_m", o.search_radius_m},
          {"timeout_s", o.timeout_s},
          {"landing", o.landing_text},
          {"shard", o.shard.count > 1
                        ? std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)
                        : std::string()}};
}

json SummariseMissions(const std::vector<MissionTrialRecord>& records, const json& campaign) {
  json s;
  s["campaign"] = campaign;
  std::set<std::string> builds;
  std::map<MissionOutcome, int> counts;
  int with_site = 0, without_site = 0, safe_with_site = 0, correct_aborts = 0;
  std::vector<double> touchdown, clearance, mission_time, estimate_max, drift_max, wall;
  std::map<std::string, std::vector<double>> phase_times;
  for (const MissionTrialRecord& r : records) {
    ++counts[r.outcome];
    builds.insert(r.palace_build);
    if (r.setup.safe_site_within_radius) {
      ++with_site;
      if (r.outcome == MissionOutcome::kLandedSafe) ++safe_with_site;
    } else {
      ++without_site;
      if (r.outcome == MissionOutcome::kAbortedCorrect) ++correct_aborts;
    }
    if (r.landed && std::isfinite(r.touchdown_error_m)) touchdown.push_back(r.touchdown_error_m);
    if (r.landed && r.touchdown_clearance_m) clearance.push_back(*r.touchdown_clearance_m);
    mission_time.push_back(r.end_s);
    if (std::isfinite(r.estimate_error_max_m)) estimate_max.push_back(r.estimate_error_max_m);
    if (std::isfinite(r.estimate_drift_max_m)) drift_max.push_back(r.estimate_drift_max_m);
    wall.push_back(r.wall_s);
    for (const auto& [name, t] : r.phase_time_s)
      phase_times[name].push_back(t);
  }
  s["campaign"]["palace_builds"] = std::vector<std::string>(builds.begin(), builds.end());
  s["trials"] = records.size();
  for (MissionOutcome o : kOutcomes)
    s[MissionOutcomeName(o)] = counts[o];
  const auto rate = [](int n, int of) { return of > 0 ? json(double(n) / of) : json(nullptr); };
  s["with_safe_site"] = {{"trials", with_site},
                         {"landed_safe", safe_with_site},
                         {"safe_landing_rate", rate(safe_with_site, with_site)}};
  s["without_safe_site"] = {{"trials", without_site},
                            {"aborted_correct", correct_aborts},
                            {"correct_abort_rate", rate(correct_aborts, without_site)}};
  s["touchdown_error_m"] = Distribution(touchdown);
  // The hazard clearance of the touchdowns (to 8 m): the smallest is the figure that matters.
  s["touchdown_clearance_m"] = Distribution(clearance);
  s["touchdown_clearance_m"]["min"] =
      clearance.empty() ? json(nullptr)
                        : json(*std::min_element(clearance.begin(), clearance.end()));
  s["mission_time_s"] = Distribution(mission_time);
  s["estimate_error_max_m"] = Distribution(estimate_max);
  s["estimate_drift_max_m"] = Distribution(drift_max);
  json phases = json::object();
  for (const auto& [name, v] : phase_times) {
    json d = Distribution(v);
    d["trials"] = d["count"];
    d.erase("count");
    d.erase("p95");
    phases[name] = d;
  }
  s["phase_time_s"] = phases;
  s["wall_s"] = Distribution(wall);
  return s;
}

std::string FormatMissionTable(const json& s) {
  std::ostringstream out;
  char line[160];
  std::snprintf(line, sizeof line, "mission campaign: %d trials (seed %u)\n",
                s.at("trials").get<int>(), s.at("campaign").at("seed").get<std::uint32_t>());
  out << line;
  for (MissionOutcome o : kOutcomes) {
    std::snprintf(line, sizeof line, "  %-17s %5d\n", MissionOutcomeName(o),
                  s.at(MissionOutcomeName(o)).get<int>());
    out << line;
  }
  const auto pct = [](const json& v) {
    return v.is_null() ? std::string("-")
                       : std::to_string(v.get<double>() * 100).substr(0, 5) + " %";
  };
  out << "  safe landings where a safe site exists: "
      << s["with_safe_site"]["landed_safe"].get<int>() << "/"
      << s["with_safe_site"]["trials"].get<int>() << " ("
      << pct(s["with_safe_site"]["safe_landing_rate"]) << ")\n";
  out << "  correct aborts where none does: "
      << s["without_safe_site"]["aborted_correct"].get<int>() << "/"
      << s["without_safe_site"]["trials"].get<int>() << " ("
      << pct(s["without_safe_site"]["correct_abort_rate"]) << ")\n";
  const json& t = s["touchdown_error_m"];
  if (t["count"].get<int>() > 0) {
    std::snprintf(line, sizeof line,
                  "  touchdown error to the chosen site: median %.3f m, p95 %.3f m, max %.3f m "
                  "(%d landings)\n",
                  t["median"].get<double>(), t["p95"].get<double>(), t["max"].get<double>(),
                  t["count"].get<int>());
    out << line;
  }
  out << "  thesis: one demonstrated landing in simulation, no rates\n";
  return out.str();
}

Expected<std::string> WriteMissionOutputs(const fs::path& dir,
                                          std::vector<MissionTrialRecord> records,
                                          const json& campaign) {
  std::sort(records.begin(), records.end(),
            [](const auto& a, const auto& b) { return a.setup.trial < b.setup.trial; });
  {
    std::ofstream f(dir / "trials.jsonl");
    for (const MissionTrialRecord& r : records)
      f << ToJson(r).dump() << "\n";
    if (!f)
      return MakeError(ErrorCode::kIoError, (dir / "trials.jsonl").string() + ": write failed");
  }
  const json summary = SummariseMissions(records, campaign);
  PALACE_RETURN_IF_ERROR(tools::WriteJsonFile(dir / "summary.json", summary));
  return FormatMissionTable(summary);
}

bool IsMissionCampaignDir(const fs::path& dir) {
  std::ifstream f(dir / "campaign.json");
  if (!f) return false;
  try {
    return json::parse(f).value("kind", "") == "mission";
  } catch (const json::exception&) {
    return false;
  }
}

Expected<MergedMissions> MergeMissionDirs(const std::vector<std::string>& dirs) {
  MergedMissions m;
  std::set<int> seen;
  json first;
  for (const std::string& d : dirs) {
    const fs::path campaign_path = fs::path(d) / "campaign.json";
    std::ifstream cf(campaign_path);
    if (!cf) return MakeError(ErrorCode::kNotFound, campaign_path.string() + ": missing");
    json c;
    try {
      c = json::parse(cf);
    } catch (const json::exception& e) {
      return MakeError(ErrorCode::kInvalidArgument, campaign_path.string() + ": " + e.what());
    }
    json key = c;
    key.erase("shard");
    if (first.is_null()) {
      first = key;
    } else if (key != first) {
      return MakeError(ErrorCode::kInvalidArgument,
                       d + ": a different campaign (" + key.dump() + " vs " + first.dump() + ")");
    }
    m.campaign["sources"].push_back(d);
    const fs::path trials_path = fs::path(d) / "trials.jsonl";
    std::ifstream tf(trials_path);
    if (!tf) return MakeError(ErrorCode::kNotFound, trials_path.string() + ": missing");
    std::string text;
    for (int line = 1; std::getline(tf, text); ++line) {
      if (text.empty()) continue;
      const std::string where = trials_path.string() + ":" + std::to_string(line);
      json j;
      try {
        j = json::parse(text);
      } catch (const json::exception& e) {
        return MakeError(ErrorCode::kInvalidArgument, where + ": " + e.what());
      }
      auto r = MissionRecordFromJson(j);
      if (!r) return r.error().WithContext(where);
      if (!seen.insert(r->setup.trial).second)
        return MakeError(ErrorCode::kInvalidArgument,
                         where + ": trial " + std::to_string(r->setup.trial) + " found twice");
      m.records.push_back(std::move(*r));
    }
  }
  if (dirs.empty()) return MakeError(ErrorCode::kInvalidArgument, "no folders to merge");
  json campaign = first;
  campaign["shard"] = "";
  campaign["sources"] = m.campaign["sources"];
  m.campaign = campaign;
  const int trials = first.value("trials", 0);
  int missing = 0;
  for (int t = 0; t < trials; ++t)
    missing += seen.count(t) ? 0 : 1;
  if (missing > 0)
    m.warnings.push_back(std::to_string(missing) + " of " + std::to_string(trials) +
                         " trials missing");
  std::sort(m.records.begin(), m.records.end(),
            [](const auto& a, const auto& b) { return a.setup.trial < b.setup.trial; });
  return m;
}

}  // namespace palace::campaign
