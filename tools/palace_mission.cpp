// palace_mission: the mission manager (thesis ch. 3) — as the daemon on LCM beside palace_sim
// or a vehicle, or with --simulate as a whole mission in this process (the simulator on memq://
// in lock-step) with its report. See kUsage and docs/mission.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "mission/mission_report.hpp"
#include "palace/core/data_dir.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission/mission_replay.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim_mission/mission_run.hpp"
#include "sim_args.hpp"

namespace {

using namespace palace;
using tools::Fail;
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: palace_mission --simulate [--mission FILE] [options] -o DIR
       palace_mission --lcm URL [--mission FILE] [options]
       palace_mission --replay LOG [--mission FILE] [--image-size WxH] [-o DIR]

The mission manager: take off, fly the mission's waypoints, survey the nominal landing point,
find a safe site with stereo and SLAD (a worker thread), switch to vision navigation and glide
down on the tracker and the monocular position estimate, touch down (thesis ch. 3;
docs/mission.md).

  --mission FILE        mission file (YAML; default: the bundled data/missions/parking_lot.yaml)
  --image-size WxH      the built-in stereo rig at this 4:3 size (default 320x240)
--simulate: the whole mission in this process, palace_sim's simulator on memq:// in lock-step,
  the same to the bit for one seed; writes DIR/mission_report.json, DIR/mission_report.png
  --world FILE          the lot (default: the bundled data/worlds/parking_lot.yaml)
  --seed N              wind, sensor errors, image noise (default 1)
  --start N,E           where the vehicle stands before take-off (default 0,0)
  --wind N,E            steady wind, m/s, the direction it blows towards (default 0,0)
  --turbulence LEVEL    none|light|moderate|severe (default none)
  --timeout S           simulated seconds before the mission counts as timed out (default 600)
  --truth-log FILE      the simulation's truth CSV
  --log FILE            an LCM log of the whole bus, each message at its simulated time (the
                        same seed writes the same log; replays with --replay, lcm-logplayer)
  -o, --output DIR      the report's folder (created)
--lcm URL: the daemon, on palace_sim's (or a vehicle's) bus; udpm:// must be loopback-only
  (ttl=0); ends at touchdown or at the rally point
  --lockstep            answer palace_sim's lock-step (default); --realtime: follow its steps
  --wall-clock          run the 10 Hz cycle on this machine's clock (a vehicle without
                        palace_sim; its sources stamp µs since the Unix epoch)
  --no-begin            wait for the operator's BEGIN (mission_command_t); default: begin at once
  --key FILE            accept only operator messages signed with this key (palace_gcs --key;
                        HMAC-SHA256, docs/mission.md "Commands and signing"); refusals are logged
  --follow              follow the bus's steps without answering them and wait for each SLAD
                        answer in its due cycle, as in lock-step: the mode for a recorded
                        lock-step mission played back by lcm-logplayer (docs/logs.md)
  --wall-timeout S      wall-clock limit (default 3600)
--replay LOG: a recorded mission (--simulate --log, or lcm-logger beside a lock-step flight)
  through the mission manager again, its inputs in the log's order on a private bus; every
  output compared with the recorded one (docs/logs.md); writes DIR/replay.json with -o
  --replay-log FILE     the replay's own outputs as an LCM log
  --replayed FILE       compare LOG's outputs with FILE's instead (a replay recorded beside
                        --follow under lcm-logplayer: scripts/replay.sh)
other:
  -q                    no progress on stderr
Exit status: 0 landed (safely, in --simulate; --replay: every output the same as recorded),
1 the mission failed, aborted or landed on a hazard (--replay: an output differs), 2 bad
arguments.
)";

Expected<fs::path> Bundled(const std::string& relative) {
  auto dir = DataDir();
  if (!dir) return dir.error();
  return *dir / relative;
}

int Simulate(const tools::CliArgs& args, const mission::MissionPlan& plan,
             const sim::StereoRig& rig) {
  if (!args.Has("output")) return Fail("--simulate writes its report to -o DIR", 2);
  std::string world_path = args.Get("world");
  if (world_path.empty()) {
    auto bundled = Bundled("worlds/parking_lot.yaml");
    if (!bundled) return Fail(bundled.error());
    world_path = bundled->string();
  }
  auto world_read = sim::ReadWorld(world_path);
  if (!world_read) return Fail(world_read.error(), 2);
  const sim::World& world = *world_read;
  auto seed = args.Number("seed", 1, 0, 4294967295.0);
  auto timeout = args.Number("timeout", 600, 10, 36000);
  for (const auto* e : {&seed, &timeout})
    if (!*e) return Fail(e->error().message, 2);
  sim_mission::MissionRunOptions o;
  o.simulation.seed = static_cast<std::uint32_t>(*seed);
  o.simulation.rig = rig;
  if (args.Has("wind")) {
    auto wind = args.Numbers("wind", 2);
    if (!wind) return Fail(wind.error().message, 2);
    o.simulation.wind.steady_inertial_mps = Eigen::Vector3d((*wind)[0], (*wind)[1], 0);
    if (o.simulation.wind.steady_inertial_mps.norm() > 20)
      return Fail("--wind: more than 20 m/s is beyond the vehicle's class", 2);
  }
  if (args.Has("turbulence")) {
    auto level = tools::ParseTurbulence(args.Get("turbulence"));
    if (!level) return Fail(level.error(), 2);
    o.simulation.wind.level = *level;
  }
  if (args.Has("start")) {
    auto start = args.Numbers("start", 2);
    if (!start) return Fail(start.error().message, 2);
    o.simulation.start_ne_m = Eigen::Vector2d((*start)[0], (*start)[1]);
  }
  o.timeout_s = *timeout;
  o.verbose = !args.Has("quiet");
  o.truth_csv = args.Get("truth-log");
  o.lcm_log = args.Get("log");
  const fs::path out = args.Get("output");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) return Fail(out.string() + ": cannot create the folder");
  auto run = sim_mission::RunSimulatedMission(world, plan, o);
  if (!run) return Fail(run.error());
  const sim_mission::MissionRunResult& r = *run;
  nlohmann::json report = tools::MissionReportJson(r, plan);
  report["version"] = tools::BuildVersion();
  report["seed"] = o.simulation.seed;
  report["world"] = world_path;
  PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "mission_report.json", report), tools::kExitFailure);
  PALACE_TOOL_CHECK(tools::WriteMissionReportPng(out / "mission_report.png", world, r, plan),
                    tools::kExitFailure);
  std::printf("%s\n", report.dump(2).c_str());
  if (!r.failure.empty()) return Fail("the mission failed: " + r.failure);
  if (!r.landed)
    return Fail(r.aborted ? "the mission aborted (see the report's events)"
                          : "no touchdown within --timeout");
  if (r.touchdown_hazard) return Fail("touched down on a hazard");
  return 0;
}

Expected<std::unique_ptr<mission::MissionManager>> MakeManager(const mission::MissionPlan& plan,
                                                               const sim::StereoRig& rig,
                                                               bool deterministic) {
  const mission::RigGeometry geometry{rig.left, rig.right, sim::TBodyFromRig(rig),
                                      rig.camera_pitch_rad};
  mission::MissionManagerOptions mo;
  mo.deterministic = deterministic;
  return mission::MissionManager::Create(plan, geometry, mo);
}

nlohmann::json ReplayJson(const mission::ReplayResult& r, const std::string& log_path,
                          const std::string& replayed_log) {
  nlohmann::json channels = nlohmann::json::array();
  for (const mission::ReplayChannel& c : r.channels)
    channels.push_back({{"channel", c.channel},
                        {"recorded", c.recorded},
                        {"replayed", c.replayed},
                        {"identical", c.identical},
                        {"first_difference", c.first_difference},
                        {"difference", c.difference}});
  nlohmann::json events = nlohmann::json::array();
  for (const auto& [t_us, line] : r.node_events)
    events.push_back({{"t_s", UsToSeconds(t_us)}, {"event", line}});
  nlohmann::json j = {{"version", tools::BuildVersion()},
                      {"log", log_path},
                      {"mode", replayed_log.empty() ? "replay" : "compare"},
                      {"identical", r.identical},
                      {"events_read", r.events},
                      {"duration_s", UsToSeconds(r.last_event_us - r.first_event_us)},
                      {"log_problem", r.log_problem},
                      {"channels", channels}};
  if (!replayed_log.empty()) {
    j["replayed_log"] = replayed_log;
    return j;
  }
  j.update({{"inputs_replayed", r.inputs},
            {"input_seq_gaps", r.input_seq_gaps},
            {"steps", r.steps},
            {"cycles", r.cycles},
            {"phase", mission::PhaseName(r.phase)},
            {"text", r.text},
            {"failure", r.failure},
            {"events", events}});
  return j;
}

int Replay(const tools::CliArgs& args, const mission::MissionPlan& plan,
           const sim::StereoRig& rig) {
  auto manager = MakeManager(plan, rig, true);
  if (!manager) return Fail(manager.error());
  fs::path out;
  if (args.Has("output")) {
    out = args.Get("output");
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out)) return Fail(out.string() + ": cannot create the folder");
  }
  mission::ReplayOptions options;
  options.verbose = !args.Has("quiet");
  options.output_log = args.Get("replay-log");
  const std::string log_path = args.Get("replay");
  auto replayed = args.Has("replayed")
                      ? mission::CompareMissionLogs(log_path, args.Get("replayed"))
                      : mission::ReplayMissionLog(log_path, std::move(*manager), options);
  if (!replayed) return Fail(replayed.error());
  const mission::ReplayResult& r = *replayed;
  const nlohmann::json report = ReplayJson(r, log_path, args.Get("replayed"));
  if (!out.empty())
    PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "replay.json", report), tools::kExitFailure);
  nlohmann::json brief = report;
  brief.erase("events");
  std::printf("%s\n", brief.dump(2).c_str());
  if (!r.log_problem.empty()) std::fprintf(stderr, "palace_mission: %s\n", r.log_problem.c_str());
  std::string lost;  // the log's own losses, which a difference may come from
  for (const auto& [channel, missing] : r.input_seq_gaps)
    lost += (lost.empty() ? "" : ", ") + std::to_string(missing) + " " + channel;
  if (!lost.empty())
    std::fprintf(stderr,
                 "palace_mission: the log misses inputs by their seq (%s): a logger that could "
                 "not keep up; the replay cannot be the flight's where they mattered\n",
                 lost.c_str());
  if (!r.failure.empty()) return Fail("the replayed mission failed: " + r.failure);
  if (!r.identical) {
    for (const mission::ReplayChannel& c : r.channels)
      if (c.first_difference >= 0)
        return Fail("the replay differs from the log on " + c.channel + ": " + c.difference);
  }
  return 0;
}

int Daemon(const tools::CliArgs& args, const mission::MissionPlan& plan,
           const sim::StereoRig& rig) {
  const std::string url = args.Get("lcm");
  if (url.rfind("memq", 0) == 0)
    return Fail("--lcm memq:// is private to one process; use --simulate, or palace_sim's URL", 2);
  if (const std::string problem = msgs::LcmUrlProblem(url); !problem.empty())
    return Fail("--lcm: " + problem, 2);
  const bool wall = args.Has("wall-clock");
  const bool follow = args.Has("follow");
  if (args.Has("lockstep") + args.Has("realtime") + wall + follow > 1)
    return Fail("give one of --lockstep, --realtime, --follow and --wall-clock", 2);
  auto wall_timeout = args.Number("wall-timeout", 3600, 1, 1e6);
  if (!wall_timeout) return Fail(wall_timeout.error().message, 2);
  lcm::LCM lcm(url);
  if (!lcm.good()) return Fail("--lcm " + url + ": LCM could not open the provider");
  // --follow: SLAD's answers waited for as in lock-step.
  auto manager = MakeManager(plan, rig, !args.Has("realtime") && !wall);
  if (!manager) return Fail(manager.error());
  mission::MissionNodeOptions no;
  no.lockstep = !args.Has("realtime") && !wall && !follow;
  no.wall_clock = wall;
  no.begin_at_start = !args.Has("no-begin");
  no.verbose = !args.Has("quiet");
  if (args.Has("key")) {
    auto verifier = mission::VerifierForKeyFile(args.Get("key"));
    if (!verifier) return Fail(verifier.error(), 2);
    no.verifier = *verifier;
  }
  auto created = mission::MissionNode::Create(&lcm, std::move(*manager), no);
  if (!created) return Fail(created.error());
  auto& node = *created;
  const TimeUs deadline = MonotonicNowUs() + SecondsToUs(*wall_timeout);
  mission::MissionManager& m = node->manager();
  while (m.phase() != mission::Phase::kLanded && m.phase() != mission::Phase::kAborted) {
    if (!node->failure().empty()) return Fail("the mission failed: " + node->failure());
    if (MonotonicNowUs() > deadline)
      return Fail("no end of the mission in " + args.Get("wall-timeout", "3600") +
                  " s of wall time (is palace_sim running on " + url + "?)");
    node->Poll();
    int wait_ms = 100;
    if (wall) {
      const TimeUs now_us = WallClockNowUs();
      wait_ms = static_cast<int>(std::clamp<TimeUs>((node->Tick(now_us) - now_us) / 1000, 0, 100));
    }
    if (lcm.handleTimeout(wait_ms) < 0) return Fail("LCM handle failed on " + url);
  }
  const bool landed = m.phase() == mission::Phase::kLanded;
  const nlohmann::json result = {{"landed", landed},
                                 {"phase", mission::PhaseName(m.phase())},
                                 {"text", m.text()},
                                 {"cycles", node->timing().cycles},
                                 {"missed_deadlines", node->timing().missed_deadlines},
                                 {"p99_cycle_ms", tools::Percentile(node->timing().cycle_ms, 0.99)},
                                 {"max_cycle_ms", node->timing().max_ms}};
  std::printf("%s\n", result.dump().c_str());
  node.reset();  // leaves the lock-step, so that palace_sim does not wait for us
  if (!landed) return Fail("the mission aborted: " + m.text());
  return 0;
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(
      argc, argv, kUsage,
      {"mission", "image-size", "world", "seed", "start", "wind", "turbulence", "timeout",
       "truth-log", "output", "lcm", "wall-timeout", "key", "log", "replay", "replay-log",
       "replayed"},
      {"help", "quiet", "simulate", "lockstep", "realtime", "wall-clock", "no-begin", "follow"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  if (args.Has("simulate") + args.Has("lcm") + args.Has("replay") != 1)
    return Fail("give one of --simulate, --lcm URL and --replay LOG", 2);
  if (args.Has("log") && !args.Has("simulate"))
    return Fail("--log records --simulate's bus; beside a flight on LCM use lcm-logger", 2);
  for (const char* option : {"replay-log", "replayed"})
    if (args.Has(option) && !args.Has("replay"))
      return Fail(std::string("--") + option + " needs --replay LOG", 2);
  std::string mission_path = args.Get("mission");
  if (mission_path.empty()) {
    auto bundled = Bundled("missions/parking_lot.yaml");
    if (!bundled) return Fail(bundled.error());
    mission_path = bundled->string();
  }
  auto plan = mission::ReadMissionPlan(mission_path);
  if (!plan) return Fail(plan.error(), 2);
  auto rig = tools::ParseImageSize(args.Get("image-size", "320x240"));
  if (!rig) return Fail(rig.error(), 2);
  if (args.Has("replay")) return Replay(args, *plan, *rig);
  return args.Has("simulate") ? Simulate(args, *plan, *rig) : Daemon(args, *plan, *rig);
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_mission", argc, argv, Run, true);
}
