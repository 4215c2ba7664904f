// palace_campaign: Monte Carlo campaigns on rendered scenes, judged against the renderer's
// ground truth. See kUsage below and docs/campaign.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "build_info.hpp"
#include "campaign_summary.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "experiments.hpp"
#include "mission_campaign.hpp"
#include "palace/io/image_file.hpp"
#include "palace/sim/world.hpp"
#include "sim_args.hpp"
#include "slad_campaign.hpp"

namespace {

using namespace palace;
using tools::Fail;
using namespace palace::campaign;
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: palace_campaign slad --trials N -o DIR [options]
       palace_campaign mission --trials N -o DIR [options]
       palace_campaign merge SHARD_DIR... -o DIR

Monte Carlo campaigns of the landing software on rendered scenes, judged against the
renderer's ground truth (docs/campaign.md).

slad: the SLAD experiments of thesis 4.1.3. Each experiment varies one variable from the
nominal setting (1 safe area, obstacle spacing 1.3 m, grid 400, lighting 80 %, height 12 m,
cameras 30 degrees from vertical, lander base 3.0 m, 15 degrees, 0.15 m):
  safe_areas  0,1,2,3 carved safe areas (Fig. 4.16)
  spacing     80,90,100,110,120 % of the lander base, no safe area (Fig. 4.17)
  grid        100..500 elevation grid cells a side, and SLAD time (Figs 4.18, 4.19)
  lighting    0,25,50,75,100 % (Fig. 4.20)
  height      10,15,20,25,30 m (Fig. 4.22)
Every trial renders a fresh random lot from a jittered viewpoint (+-1.5 m, yaw +-10 deg,
roll and pitch +-3 deg, height +-3 %), runs the stereo pipeline and SLAD, and judges the
answer: success, false_positive (a site that is not safe) or false_negative (no site though
a safe one is in full view).
  --trials N            trials per condition (>= 1)
  --experiments LIST    comma list of safe_areas, spacing, grid, lighting, height
                        (default: all)
  --seed S              campaign seed (default 1); trial t of condition c is seeded by
                        a hash of (S, c, t), so any trial can be rerun alone
  --shard i/N           run only the trials whose index k in the ordered list of
                        (condition, trial) has k % N == i - 1 (1 <= i <= N); merge the
                        shards' folders afterwards
  --pyramid-level L     stereo on images halved L times: 0, 1 or 2 (default 0)
  --threads T           stereo matcher and refinement threads (default 1)
  --noise-sigma DN      camera read noise in 8-bit levels (default 1)
  --frames N            stereo frames per trial, hovering at its pose (each its own sensor
                        noise), their range maps averaged before SLAD, whose noise model
                        counts them (1..16, default 1)
  --paths 5|3           the stereo's semi-global matching paths: 5 (default), or 3 without
                        the two diagonals (faster; docs/stereo.md)
  --supersample S       render each pixel from S x S samples, 1..3 (default 2: painted lines
                        and outlines anti-aliased as a real camera's optics do; 1 is faster)
  --truth-cell M        truth grid cell in metres (default 0.05)
  --fixed-roughness     SLAD's roughness limit fixed at 0.15 m, as in the thesis
                        (default: SLAD's dynamic limit from the stereo noise)
  --calibrated-noise    SLAD's stereo noise model at its calibrated 0.1 px in every frame
                        (default: raised to the stereo's own estimate of the frame's
                        disparity error, from its images' noise and texture, where larger)
  --fixed-exposure      the cameras at their nominal exposure, as the thesis's images (default:
                        each trial's exposure settled by the flight simulator's auto-exposure
                        at its pose: a dim lot brightened up to the shutter limit)
  --texture FILE        every lot's ground textured with this photograph (any image OpenCV
                        reads, as grey, tiled with mirrored repeats) instead of the
                        procedural texture; recorded as its file name
  --texture-m-per-px M  the photograph's scale on the ground (default 0.02)
  --gl-backend auto|egl|osmesa   (default auto; also PALACE_GL_BACKEND)
  --save-failures       pictures of every false positive and false negative, in
                        DIR/pictures/<condition>_<trial>/: left_site.png (SLAD's answer),
                        slad_maps.png (its six maps), truth.png (the truth over the camera
                        image: green safe, red unsafe, SLAD's site circled), trial.json
  --save-trials         the same pictures for every trial
  --only LIST           run only these trials, a comma list of <condition>#<trial>, e.g.
                        height=10#7,safe_areas=1#12 (with --save-trials: to look again)
  -o, --output DIR      output folder (created)
mission: whole missions (docs/mission.md, "Campaigns"), each in lock-step as palace_mission
--simulate flies it: a fresh random lot (1-3 safe areas near the nominal landing point in a
90 m field of cars and boxes; or, for a share of the trials, a field that reaches past the
search radius with no safe site in it), take-off from a random point and heading on the open
ground around the field, the flight at 15 m to the nominal point, the landing procedure;
steady wind of random direction and speed, and turbulence. Outcomes: landed_safe,
landed_hazard, aborted_correct (no safe site within the radius), aborted_needless, lost (the
estimate or the touchdown over 3 m off), crashed (touchdown outside the final descent or over
1.5 m/s), timed_out, error.
  --trials N            missions (>= 1)
  --seed S              campaign seed (default 1); trial t is seeded by a hash of (S, t)
  --shard i/N           only the trials t with t % N == i - 1; merge the folders afterwards
                        (scripts/slurm_campaign.sh runs the shards as a Slurm job array)
  --image-size WxH      the built-in stereo rig at this 4:3 size (default 640x480, the
                        thesis's cameras; 320x240 is ~3x faster and lands less safely)
  --no-site-fraction F  share of lots with no safe site within the radius (default 0.05)
  --max-wind MPS        steady wind up to this speed (default 4.5)
  --turbulence LEVEL    none|light|moderate|severe (default moderate)
  --search-radius M     the mission's search radius, abort past it (default 100)
  --timeout S           simulated seconds a mission may take (default 7200)
  --landing FIELDS      the plan's landing settings, as a mission file's landing: map, e.g.
                        "constant_estimate_below_m: 2, glide_step_m: 4" (default: its
                        defaults; the search radius is --search-radius's)
  --save-failures       DIR/missions/trial_<t>/ (world.yaml, mission_report.json and .png) of
                        every mission that did not end landed_safe or aborted_correct
  --save-missions       the same for every mission
  --only LIST           run only these trials, a comma list of numbers (to look again)
  writes campaign.json (the options) first, trials.jsonl (a line per mission as it ends) and
  summary.json (outcome counts, safe-landing and correct-abort rates, touchdown_error_m
  {median, p95, max}, phase times); prints the table.
merge: concatenates the trials of shard folders of one campaign (refusing a trial found
twice and shards of different campaigns) and writes the same outputs for the whole.
  -o, --output DIR      output folder (created; may be one of the inputs)

writes: trials.jsonl (one JSON object per trial), summary.json (counts and rates per
condition), slad_<experiment>.png per experiment and slad_grid_time.png (with grid);
prints the table of outcomes beside the thesis's findings; progress goes to stderr.
--version prints the sources it was built from.
Exit status: 0 success, 1 failure, 2 bad command line.
)";

std::string Duration(double seconds) {
  char text[32];
  if (seconds < 90)
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  else if (seconds < 5400)
    std::snprintf(text, sizeof(text), "%.1f min", seconds / 60);
  else
    std::snprintf(text, sizeof(text), "%.1f h", seconds / 3600);
  return text;
}

Expected<int> WholeNumber(const tools::CliArgs& args, const std::string& name, double fallback,
                          double lo, double hi) {
  auto v = args.Number(name, fallback, lo, hi);
  if (!v) return v.error();
  if (*v != std::floor(*v))
    return MakeError(ErrorCode::kInvalidArgument,
                     "--" + name + " must be a whole number, got " + args.Get(name));
  return static_cast<int>(*v);
}

fs::path MakeOutputDir(const tools::CliArgs& args, std::string* error) {
  const fs::path out = args.Get("output");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) *error = out.string() + ": cannot create (" + ec.message() + ")";
  return out;
}

// What slad and mission both require of their command lines: --help answered, no positional
// argument, --trials and -o given. An exit code when the command ends here.
std::optional<int> CheckRunArgs(const tools::CliArgs& args, const std::string& command) {
  if (args.Has("help")) {
    std::cout << kUsage;
    return tools::kExitOk;
  }
  if (!args.positional().empty())
    return Fail(command + ": unexpected argument '" + args.positional()[0] + "'", 2);
  if (!args.Has("trials")) return Fail(command + ": --trials N is required", 2);
  if (!args.Has("output")) return Fail(command + ": an output folder is required (-o DIR)", 2);
  return std::nullopt;
}

// "height=10#7,safe_areas=1#12": trials of the campaign's own conditions.
Expected<std::set<std::pair<std::string, int>>> ParseTrialList(
    const std::string& list, const std::vector<std::string>& experiments, int trials) {
  std::set<std::string> ids;
  for (const Condition& c : ConditionsOf(experiments))
    ids.insert(c.id);
  std::set<std::pair<std::string, int>> out;
  for (const std::string& item : tools::SplitList(list)) {
    const std::size_t hash = item.find('#');
    const auto bad = [&item](const std::string& why) {
      return MakeError(ErrorCode::kInvalidArgument, "'" + item + "': " + why);
    };
    if (hash == std::string::npos) return bad("want <condition>#<trial>, e.g. height=10#7");
    const std::string id = item.substr(0, hash), number = item.substr(hash + 1);
    if (!ids.count(id)) return bad("no condition '" + id + "' in the experiments run");
    char* end = nullptr;
    const long t = std::strtol(number.c_str(), &end, 10);
    if (number.empty() || *end != '\0' || t < 0 || t >= trials)
      return bad("the trial must be a whole number from 0 to " + std::to_string(trials - 1));
    out.insert({id, static_cast<int>(t)});
  }
  if (out.empty()) return MakeError(ErrorCode::kInvalidArgument, "the list is empty");
  return out;
}

// slad's options from the command line (exit 2 on a bad one, the message starting "slad: ").
int ParseSladCampaignOptions(const tools::CliArgs& args, SladCampaignOptions* o) {
  auto trials = WholeNumber(args, "trials", 1, 1, 1e6);
  auto seed = args.Number("seed", 1, 0, 4294967295.0);
  auto level = WholeNumber(args, "pyramid-level", 0, 0, 2);
  auto threads = WholeNumber(args, "threads", 1, 1, 64);
  auto supersample = WholeNumber(args, "supersample", 2, 1, 3);
  auto frames = WholeNumber(args, "frames", 1, 1, 16);
  auto paths = WholeNumber(args, "paths", 5, -1e9, 1e9);  // 3 or 5, checked below
  auto noise = args.Number("noise-sigma", 1.0, 0, 64);
  auto cell = args.Number("truth-cell", 0.05, 0.01, 1);
  for (const auto* e : {&trials, &level, &threads, &supersample, &frames, &paths})
    if (!*e) return Fail("slad: " + e->error().message, 2);
  for (const auto* e : {&seed, &noise, &cell})
    if (!*e) return Fail("slad: " + e->error().message, 2);
  if (*paths != 3 && *paths != 5)
    return Fail("slad: --paths must be 3 or 5, got " + args.Get("paths"), 2);
  if (*seed != std::floor(*seed))
    return Fail("slad: --seed must be a whole number, got " + args.Get("seed"), 2);
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      o->experiments,
      ParseExperimentList(args.Get("experiments", "safe_areas,spacing,grid,lighting,height")),
      tools::kExitUsage, "slad");
  if (args.Has("shard")) {
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->shard, ParseShard(args.Get("shard")), tools::kExitUsage,
                                       "slad");
  }
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->backend,
                                     sim::ParseGlBackend(args.Get("gl-backend", "auto")),
                                     tools::kExitUsage, "slad: --gl-backend");
  o->trials = *trials;
  o->seed = static_cast<std::uint32_t>(*seed);
  o->pyramid_level = *level;
  o->threads = *threads;
  o->noise_sigma_dn = *noise;
  o->supersample = *supersample;
  o->frames = *frames;
  o->stereo_paths = *paths;
  o->truth_cell_m = *cell;
  o->fixed_roughness = args.Has("fixed-roughness");
  o->calibrated_noise = args.Has("calibrated-noise");
  o->auto_exposure = !args.Has("fixed-exposure");
  if (args.Has("texture")) {
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->ground_texture,
                                       sim::ResolveGroundImagePath(args.Get("texture")),
                                       tools::kExitFailure, "slad: --texture");
  }
  auto texture_scale = args.Number("texture-m-per-px", 0.02, 1e-4, 10);
  if (!texture_scale) return Fail("slad: " + texture_scale.error().message, 2);
  o->ground_texture_m_per_px = *texture_scale;
  if (args.Has("only")) {
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->only,
                                       ParseTrialList(args.Get("only"), o->experiments, o->trials),
                                       tools::kExitUsage, "slad: --only");
  }
  return tools::kExitOk;
}

// Runs the tasks in turn, each record written to trials_file (trials_path) as it is made (a
// campaign cut short keeps its trials), with progress on stderr.
int RunSladTrials(SladCampaign* campaign, const std::vector<TrialTask>& tasks,
                  const fs::path& trials_path, std::ofstream* trials_file,
                  std::vector<TrialRecord>* records) {
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto t_trial = std::chrono::steady_clock::now();
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
        TrialRecord record, campaign->Run(tasks[i]), tools::kExitFailure,
        tasks[i].condition.id + " trial " + std::to_string(tasks[i].trial));
    *trials_file << ToJson(record).dump() << "\n";
    trials_file->flush();
    if (!*trials_file) return Fail(trials_path.string() + ": write failed");
    const auto now = std::chrono::steady_clock::now();
    const double trial_s = std::chrono::duration<double>(now - t_trial).count();
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const double eta =
        elapsed / static_cast<double>(i + 1) * static_cast<double>(tasks.size() - i - 1);
    std::cerr << "palace_campaign: trial " << i + 1 << "/" << tasks.size() << " "
              << record.condition << " #" << record.trial << ": " << OutcomeName(record.outcome)
              << (record.outcome == Outcome::kError ? " (" + record.error + ")" : std::string())
              << " [" << Duration(trial_s) << "; elapsed " << Duration(elapsed) << ", ETA "
              << Duration(eta) << "]\n";
    records->push_back(std::move(record));
  }
  return tools::kExitOk;
}

// The campaign's description in summary.json.
CampaignInfo SladCampaignInfo(const SladCampaignOptions& o, bool sharded) {
  CampaignInfo info;
  info.seed = o.seed;
  info.trials_per_condition = o.trials;
  info.pyramid_level = o.pyramid_level;
  info.frames = o.frames;
  info.paths = o.stereo_paths;
  info.noise_model = o.NoiseModelName();
  info.ground_texture = fs::path(o.ground_texture).filename().string();
  info.exposure = o.ExposureName();
  info.palace_builds = {tools::BuildVersion()};
  if (sharded) info.shard = std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count);
  info.experiments = o.experiments;
  return info;
}

int RunSlad(int argc, char** argv) {
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      const tools::CliArgs args,
      tools::CliArgs::Parse(argc, argv,
                            {"trials", "experiments", "seed", "shard", "pyramid-level", "threads",
                             "noise-sigma", "supersample", "truth-cell", "gl-backend", "only",
                             "frames", "paths", "texture", "texture-m-per-px", "output"},
                            {"help", "fixed-roughness", "calibrated-noise", "fixed-exposure",
                             "save-failures", "save-trials"}),
      tools::kExitUsage, "slad");
  if (const auto code = CheckRunArgs(args, "slad")) return *code;
  SladCampaignOptions o;
  if (const int code = ParseSladCampaignOptions(args, &o); code != tools::kExitOk) return code;
  cv::setNumThreads(o.threads);

  std::string error;
  const fs::path out = MakeOutputDir(args, &error);
  if (!error.empty()) return Fail(error);
  if (args.Has("save-failures") || args.Has("save-trials"))
    o.pictures_dir = (out / "pictures").string();
  o.pictures_of_all = args.Has("save-trials");
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto campaign, SladCampaign::Create(o), tools::kExitFailure);

  const std::vector<TrialTask> tasks = ShardTasks(o);
  const fs::path trials_path = out / "trials.jsonl";
  std::ofstream trials_file(trials_path);
  if (!trials_file) return Fail(trials_path.string() + ": cannot write");
  std::cerr << "palace_campaign: " << tasks.size() << " trials ("
            << ConditionsOf(o.experiments).size() << " conditions x " << o.trials << " trials"
            << (args.Has("shard") ? ", shard " + args.Get("shard") : std::string()) << ") into "
            << out.string() << ", " << tools::BuildVersion() << "\n";
  std::vector<TrialRecord> records;
  if (const int code = RunSladTrials(campaign.get(), tasks, trials_path, &trials_file, &records);
      code != tools::kExitOk)
    return code;
  PALACE_TOOL_ASSIGN_OR_FAIL(
      const std::string table,
      WriteSummaryOutputs(out, records, SladCampaignInfo(o, args.Has("shard"))),
      tools::kExitFailure);
  std::cout << table;
  return 0;
}

// mission's options from the command line (exit 2 on a bad one, the message starting "mission: ").
int ParseMissionCampaignOptions(const tools::CliArgs& args, MissionCampaignOptions* o) {
  auto trials = WholeNumber(args, "trials", 1, 1, 1e6);
  if (!trials) return Fail("mission: " + trials.error().message, 2);
  auto seed = args.Number("seed", 1, 0, 4294967295.0);
  auto fraction = args.Number("no-site-fraction", 0.05, 0, 1);
  auto wind = args.Number("max-wind", 4.5, 0, 20);
  auto radius = args.Number("search-radius", 100, 5, 1000);
  auto timeout = args.Number("timeout", 7200, 10, 36000);
  for (const auto* e : {&seed, &fraction, &wind, &radius, &timeout})
    if (!*e) return Fail("mission: " + e->error().message, 2);
  if (*seed != std::floor(*seed))
    return Fail("mission: --seed must be a whole number, got " + args.Get("seed"), 2);
  if (args.Has("shard")) {
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->shard, ParseShard(args.Get("shard")), tools::kExitUsage,
                                       "mission");
  }
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(o->turbulence,
                                     tools::ParseTurbulence(args.Get("turbulence", "moderate")),
                                     tools::kExitUsage, "mission");
  o->image_size = args.Get("image-size", "640x480");
  if (auto rig = tools::ParseImageSize(o->image_size); !rig)
    return Fail("mission: " + rig.error().message, 2);
  o->trials = *trials;
  o->seed = static_cast<std::uint32_t>(*seed);
  o->no_site_fraction = *fraction;
  o->max_wind_mps = *wind;
  o->search_radius_m = *radius;
  o->timeout_s = *timeout;
  if (args.Has("landing")) {
    o->landing_text = args.Get("landing");
    if (o->landing_text.find("search_radius_m") != std::string::npos)
      return Fail("mission: --landing: set the search radius with --search-radius", 2);
    if (Status st = mission::ParseLandingSettings(o->landing_text, "--landing", &o->landing); !st)
      return Fail("mission: " + st.error().message, 2);
  }
  for (const std::string& item : tools::SplitList(args.Get("only"))) {
    char* end = nullptr;
    const long t = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || t < 0 || t >= o->trials)
      return Fail("mission: --only: '" + item + "' is not a trial number from 0 to " +
                      std::to_string(o->trials - 1),
                  2);
    o->only.insert(static_cast<int>(t));
  }
  return tools::kExitOk;
}

int RunMission(int argc, char** argv) {
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      const tools::CliArgs args,
      tools::CliArgs::Parse(
          argc, argv,
          {"trials", "seed", "shard", "image-size", "no-site-fraction", "max-wind", "turbulence",
           "search-radius", "timeout", "landing", "only", "output"},
          {"help", "save-failures", "save-missions"}),
      tools::kExitUsage, "mission");
  if (const auto code = CheckRunArgs(args, "mission")) return *code;
  MissionCampaignOptions o;
  if (const int code = ParseMissionCampaignOptions(args, &o); code != tools::kExitOk) return code;
  std::string error;
  const fs::path out = MakeOutputDir(args, &error);
  if (!error.empty()) return Fail(error);
  if (args.Has("save-failures") || args.Has("save-missions"))
    o.reports_dir = (out / "missions").string();
  o.reports_of_all = args.Has("save-missions");
  const nlohmann::json campaign = CampaignJson(o);
  PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "campaign.json", campaign), tools::kExitFailure);
  std::vector<int> trials;
  for (int t = 0; t < o.trials; ++t)
    if (o.shard.Runs(t) && (o.only.empty() || o.only.count(t))) trials.push_back(t);
  const fs::path trials_path = out / "trials.jsonl";
  std::ofstream trials_file(trials_path);
  if (!trials_file) return Fail(trials_path.string() + ": cannot write");
  std::cerr << "palace_campaign: " << trials.size() << " missions"
            << (args.Has("shard") ? " (shard " + args.Get("shard") + ")" : std::string())
            << " into " << out.string() << ", " << tools::BuildVersion() << "\n";
  std::vector<MissionTrialRecord> records;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < trials.size(); ++i) {
    PALACE_TOOL_ASSIGN_OR_FAIL(MissionTrialRecord r, RunMissionTrial(o, trials[i]),
                               tools::kExitFailure);
    trials_file << ToJson(r).dump() << "\n";
    trials_file.flush();
    if (!trials_file) return Fail(trials_path.string() + ": write failed");
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta =
        elapsed / static_cast<double>(i + 1) * static_cast<double>(trials.size() - i - 1);
    std::cerr << "palace_campaign: mission " << i + 1 << "/" << trials.size() << " #" << trials[i]
              << ": " << MissionOutcomeName(r.outcome) << " after " << Duration(r.end_s)
              << " simulated [" << Duration(r.wall_s) << "; elapsed " << Duration(elapsed)
              << ", ETA " << Duration(eta) << "]\n";
    records.push_back(std::move(r));
  }
  trials_file.close();
  PALACE_TOOL_ASSIGN_OR_FAIL(const std::string table,
                             WriteMissionOutputs(out, std::move(records), campaign),
                             tools::kExitFailure);
  std::cout << table;
  return 0;
}

int RunMissionMerge(const tools::CliArgs& args) {
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const MergedMissions merged,
                                     MergeMissionDirs(args.positional()), tools::kExitFailure,
                                     "merge");
  for (const std::string& w : merged.warnings)
    std::cerr << "palace_campaign: merge: warning: " << w << "\n";
  std::string error;
  const fs::path out = MakeOutputDir(args, &error);
  if (!error.empty()) return Fail(error);
  PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "campaign.json", merged.campaign),
                    tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(const std::string table,
                             WriteMissionOutputs(out, merged.records, merged.campaign),
                             tools::kExitFailure);
  std::cerr << "palace_campaign: merged " << merged.records.size() << " missions from "
            << args.positional().size() << " folders into " << out.string() << "\n";
  std::cout << table;
  return 0;
}

int RunMerge(int argc, char** argv) {
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const tools::CliArgs args,
                                     tools::CliArgs::Parse(argc, argv, {"output"}, {"help"}),
                                     tools::kExitUsage, "merge");
  if (args.Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.positional().empty())
    return Fail("merge: give the shard folders to merge (merge DIR... -o DIR)", 2);
  if (!args.Has("output")) return Fail("merge: an output folder is required (-o DIR)", 2);
  if (IsMissionCampaignDir(args.positional()[0])) return RunMissionMerge(args);
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const MergedCampaign merged, MergeShardDirs(args.positional()),
                                     tools::kExitFailure, "merge");
  for (const std::string& w : merged.warnings)
    std::cerr << "palace_campaign: merge: warning: " << w << "\n";
  std::string error;
  const fs::path out = MakeOutputDir(args, &error);
  if (!error.empty()) return Fail(error);
  PALACE_TOOL_CHECK(WriteTrials(out / "trials.jsonl", merged.records), tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(const std::string table,
                             WriteSummaryOutputs(out, merged.records, merged.info),
                             tools::kExitFailure);
  std::cerr << "palace_campaign: merged " << merged.records.size() << " trials from "
            << merged.info.sources.size() << " folders into " << out.string() << "\n";
  std::cout << table;
  return 0;
}

int Run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help") {
    std::cout << kUsage;
    return 0;
  }
  // The subcommand's own arguments: argv[1] takes argv[0]'s place.
  if (command == "slad") return RunSlad(argc - 1, argv + 1);
  if (command == "mission") return RunMission(argc - 1, argv + 1);
  if (command == "merge") return RunMerge(argc - 1, argv + 1);
  return Fail("unknown command '" + command + "' (slad, mission or merge; see --help)", 2);
}

}  // namespace

int main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  return palace::tools::RunTool("palace_campaign", argc, argv, Run);
}
