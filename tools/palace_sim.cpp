// palace_sim: the flying simulator on LCM — vehicle, wind, sensors and cameras
// from the true state, real time or lock-step. See kUsage and docs/flight_sim.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/core/data_dir.hpp"
#include "palace/io/image_file.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/sim_bus/sim_bus.hpp"
#include "sim_args.hpp"

namespace {

using namespace palace;
using tools::Fail;
using json = nlohmann::json;

constexpr const char* kUsage = R"(usage: palace_sim [options]

Fly the simulated helicopter over a world and publish what its sensors measure on LCM
(docs/flight_sim.md, docs/messages.md): dynamic state (AHRS attitude + navigation) 100 Hz,
GPS, laser, sonar, skid switches 10 Hz, stereo pairs rendered from the true state at 10 Hz,
waypoint achieved and vehicle status; it flies the vehicle waypoint, heading and command
requests it receives, on GPS or (after a PALACE_NAV_SOURCE switch) on palace's position
estimate alone.

world and vehicle:
  --world FILE          world YAML (default: the bundled worlds/parking_lot.yaml)
  --seed N              wind, sensor errors, image noise (default 1)
  --start N,E,D,YAW     start: metres NED and degrees; D may be 'ground' (default 0,0,ground,0:
                        on the skids at the origin)
  --wind N,E,D          steady wind, m/s, the direction it blows towards (default 0,0,0)
  --turbulence LEVEL    none|light|moderate|severe Dryden turbulence (MIL-F-8785C; default none)
  --w20 MPS             the turbulence level's W20 instead (thesis-scale gusts: 0.45 to 4)
pacing and bus:
  --lcm URL             LCM provider (default: memq://, the simulator alone); udpm:// must carry
                        ttl=0 (docs/messages.md, "Network")
  --lockstep            simulated time advances when every registered client has answered the
                        step (default)
  --realtime            steps at wall-clock rate; requests are taken as they come
  --clients N           lock-step: wait for N clients to register before step 0 (default 0)
  --client-timeout S    lock-step: a step not answered in S seconds ends the run (default 10)
  --duration S          simulated seconds to run (default 60; 0 with --realtime: until killed)
  --until-landed        end the run 1 s after touchdown (or at --duration)
  --truth-log FILE      CSV: true state, wind, navigation and every sensor sample at each step
                        (byte-identical for the same seed, arguments and client requests)
sensors:
  --camera-rate HZ      stereo pairs per second (default 10; 0: no cameras, no GL)
  --image-size WxH      the built-in rig at 640x480 (default) or another 4:3 size (320x240)
  --image-encoding E    gray8|png|jpeg on PALACE_STEREO_IMAGES (default gray8)
  --jpeg-quality Q      1..100 (default 90)
  --lighting LEVEL      scene lighting 0..1 (default: the world's)
  --no-auto-exposure    keep the exposure fixed (default: mean-brightness auto-exposure)
  --gps-rate HZ         5 or 10 (default 10); --gps-denied-at S  GPS lost from S seconds on
  --latency LIST        transport latency per channel, ms, added to delivery only (the stamps
                        stay measurement times): state=130,gps=50,laser=0,sonar=0,skids=0,images=100
other:
  --summary FILE        JSON summary (also printed on stdout)
  -q                    no progress on stderr
)";

Expected<std::string> DefaultWorld() {
  auto dir = DataDir();
  if (!dir) return dir.error();
  return (*dir / "worlds" / "parking_lot.yaml").string();
}

Status ParseLatency(const std::string& text, sim::ChannelLatencies* l) {
  for (const std::string& item : tools::SplitList(text)) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      return MakeError(ErrorCode::kInvalidArgument, "--latency: '" + item + "' is not CHANNEL=MS");
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    char* end = nullptr;
    const double ms = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(ms >= 0 && ms <= 2000))
      return MakeError(ErrorCode::kInvalidArgument, "--latency " + name + ": '" + value +
                                                        "' is not a number of ms in [0, 2000]");
    const TimeUs us = SecondsToUs(ms * 1e-3);
    if (name == "state")
      l->state_us = us;
    else if (name == "gps")
      l->gps_us = us;
    else if (name == "laser")
      l->laser_us = us;
    else if (name == "sonar")
      l->sonar_us = us;
    else if (name == "skids")
      l->skids_us = us;
    else if (name == "images")
      l->images_us = us;
    else
      return MakeError(
          ErrorCode::kInvalidArgument,
          "--latency: unknown channel '" + name + "' (state, gps, laser, sonar, skids, images)");
  }
  return Status::Ok();
}

// Everything the command line sets, checked.
struct SimConfig {
  std::string world_path;
  sim::World world;
  sim::SimulationOptions sim;
  sim_bus::SimBusOptions bus;
  std::string url = "memq://";
  int clients = 0;
  double client_timeout_s = 10;
  TimeUs end_us = 0, gps_denied_us = -1;
  bool realtime = false, quiet = false, until_landed = false;
  std::string truth_path, summary_path;
};

Status ParseStart(const std::string& text, sim::SimulationOptions* o) {
  const auto f = tools::SplitList(text);
  if (f.size() != 4)
    return MakeError(ErrorCode::kInvalidArgument, "--start needs N,E,D,YAW (D may be 'ground')");
  double v[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    if (i == 2 && f[2] == "ground") continue;
    char* end = nullptr;
    v[i] = std::strtod(f[i].c_str(), &end);
    if (f[i].empty() || *end != '\0' || !std::isfinite(v[i]))
      return MakeError(ErrorCode::kInvalidArgument,
                       "--start: '" + f[i] + "' is not a finite number");
  }
  o->start_ne_m = Eigen::Vector2d(v[0], v[1]);
  if (f[2] != "ground") o->start_d_m = v[2];
  o->start_yaw_rad = DegToRad(v[3]);
  return Status::Ok();
}

// The command line into a SimConfig; 0, or the exit code to stop with (after the message).
int ParseConfig(const tools::CliArgs& args, SimConfig* c) {
  if (args.Has("lockstep") && args.Has("realtime"))
    return Fail("give one of --lockstep and --realtime", 2);
  c->realtime = args.Has("realtime");
  c->quiet = args.Has("quiet");
  c->until_landed = args.Has("until-landed");
  c->truth_path = args.Get("truth-log");
  c->summary_path = args.Get("summary");
  const bool realtime = c->realtime;
  std::string& world_path = c->world_path;
  world_path = args.Get("world");
  if (world_path.empty()) {
    PALACE_TOOL_ASSIGN_OR_FAIL(world_path, DefaultWorld(), tools::kExitFailure);
  }
  PALACE_TOOL_ASSIGN_OR_FAIL(c->world, sim::ReadWorld(world_path), tools::kExitUsage);
  if (args.Has("lighting")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(c->world.lighting.level, args.Number("lighting", 1, 0, 1),
                               tools::kExitUsage);
  }

  sim::SimulationOptions& o = c->sim;
  auto seed = args.Number("seed", 1, 0, 4294967295.0);
  auto duration = args.Number("duration", 60, 0, 1e6);
  auto clients = args.Number("clients", 0, 0, 64);
  auto client_timeout = args.Number("client-timeout", 10, 0.01, 3600);
  auto camera_rate = args.Number("camera-rate", 10, 0, 100);
  auto jpeg_quality = args.Number("jpeg-quality", 90, 1, 100);
  auto gps_rate = args.Number("gps-rate", 10, 1, 100);
  auto denied_at = args.Number("gps-denied-at", -1, 0, 1e6);
  auto w20 = args.Number("w20", -1, 0, 50);
  for (const auto* e : {&seed, &duration, &clients, &client_timeout, &camera_rate, &jpeg_quality,
                        &gps_rate, &denied_at, &w20})
    if (!*e) return Fail(e->error().message, 2);
  if (*seed != std::floor(*seed) || *clients != std::floor(*clients))
    return Fail("--seed and --clients must be whole numbers", 2);
  if (!realtime && *duration == 0) return Fail("--duration 0 (unbounded) needs --realtime", 2);
  o.seed = static_cast<std::uint32_t>(*seed);
  o.camera_rate_hz = *camera_rate;
  o.gps_rate_hz = *gps_rate;
  o.auto_exposure.enabled = !args.Has("no-auto-exposure");
  if (args.Has("start")) PALACE_TOOL_CHECK(ParseStart(args.Get("start"), &o), 2);
  if (args.Has("wind")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> wind, args.Numbers("wind", 3),
                               tools::kExitUsage);
    o.wind.steady_inertial_mps = Eigen::Vector3d(wind[0], wind[1], wind[2]);
    if (o.wind.steady_inertial_mps.norm() > 20)
      return Fail("--wind: more than 20 m/s is beyond the vehicle's class", 2);
  }
  if (args.Has("turbulence")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(o.wind.level, tools::ParseTurbulence(args.Get("turbulence")),
                               tools::kExitUsage);
  }
  o.wind.w20_override_mps = *w20;
  if (args.Has("latency"))
    PALACE_TOOL_CHECK(ParseLatency(args.Get("latency"), &o.latency), tools::kExitUsage);
  if (args.Has("image-size")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(o.rig, tools::ParseImageSize(args.Get("image-size")),
                               tools::kExitUsage);
  }
  sim_bus::SimBusOptions bo;
  bo.pacing = realtime ? sim_bus::Pacing::kRealtime : sim_bus::Pacing::kLockstep;
  bo.answer_timeout_us = SecondsToUs(*client_timeout);
  bo.jpeg_quality = static_cast<int>(*jpeg_quality);
  if (args.Has("image-encoding")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(
        bo.image_encoding, bus::ParseImageEncoding(args.Get("image-encoding")), tools::kExitUsage);
  }

  c->url = args.Get("lcm", "memq://");
  if (const std::string problem = msgs::LcmUrlProblem(c->url); !problem.empty())
    return Fail("--lcm: " + problem, 2);
  c->clients = static_cast<int>(*clients);
  c->client_timeout_s = *client_timeout;
  c->end_us = SecondsToUs(*duration);
  c->gps_denied_us = *denied_at >= 0 ? SecondsToUs(*denied_at) : -1;
  c->bus = bo;
  return 0;
}

// Steps until the duration (or the touchdown, with --until-landed), paced by the wall clock in
// real time; the truth log gets a row per step. An error ends the run (the summary says it).
Status Fly(const SimConfig& c, sim::Simulation& s, sim_bus::SimBus& bus, lcm::LCM& lcm,
           std::ofstream* truth) {
  const auto run0 = std::chrono::steady_clock::now();
  auto next_tick = run0;
  TimeUs next_progress_us = 10'000'000;
  while (c.end_us == 0 || s.t_us() < c.end_us) {
    if (c.until_landed && s.status().touchdown &&
        s.t_us() >= s.status().touchdown->t_us + 1'000'000)
      break;
    if (c.gps_denied_us >= 0 && s.t_us() >= c.gps_denied_us && !s.status().on_ground)
      s.SetGpsDenied(true);
    if (truth->is_open()) s.WriteTruthRow(*truth);
    PALACE_RETURN_IF_ERROR(bus.RunStep());
    if (c.realtime) {
      // Wall-clock pacing; requests that arrive while waiting are applied at the next step.
      next_tick += std::chrono::microseconds(c.sim.step_us);
      for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              next_tick - std::chrono::steady_clock::now())
                              .count();
        if (left <= 0) break;
        lcm.handleTimeout(static_cast<int>(left));
      }
    }
    if (!c.quiet && s.t_us() >= next_progress_us) {
      next_progress_us += 10'000'000;
      const auto& p = s.truth().p_inertial_m;
      std::fprintf(stderr, "palace_sim: t = %.0f s, at (%.1f, %.1f, %.1f), %s, %lld frames\n",
                   UsToSeconds(s.t_us()), p.x(), p.y(), p.z(),
                   s.status().on_ground ? "on the ground" : sim::FlightModeName(s.status().mode),
                   static_cast<long long>(bus.published_frames()));
    }
  }
  return Status::Ok();
}

json SummaryJson(const SimConfig& c, const sim::Simulation& s, sim_bus::SimBus& bus, double setup_s,
                 double wall_s, const std::string& error) {
  const sim::VehicleStatus& st = s.status();
  json summary = {
      {"version", tools::BuildVersion()},
      {"world", c.world_path},
      {"seed", c.sim.seed},
      {"pacing", c.realtime ? "realtime" : "lockstep"},
      {"lcm", c.url},
      {"clients", bus.server().clients()},
      {"steps", s.step()},
      {"sim_s", UsToSeconds(s.t_us())},
      {"wall_s", wall_s},
      {"setup_s", setup_s},
      {"realtime_factor", wall_s > 0 ? UsToSeconds(s.t_us()) / wall_s : 0.0},
      {"frames", bus.published_frames()},
      {"time_split_s",
       {{"render", s.timing().render_us * 1e-6},
        {"dynamics", s.timing().dynamics_us * 1e-6},
        {"sensors", s.timing().sensors_us * 1e-6},
        {"bus_publish", bus.timing().publish_us * 1e-6},
        {"bus_wait", bus.timing().wait_us * 1e-6}}},
      {"final_p_inertial_m",
       {s.truth().p_inertial_m.x(), s.truth().p_inertial_m.y(), s.truth().p_inertial_m.z()}},
      {"mode", st.on_ground ? "on_ground" : sim::FlightModeName(st.mode)},
      {"rejected_requests", st.rejected_count},
      {"last_rejection", st.last_rejection},
      {"error", error},
  };
  if (st.touchdown) {
    summary["touchdown"] = {
        {"t_s", UsToSeconds(st.touchdown->t_us)},
        {"p_inertial_m",
         {st.touchdown->pose.p_inertial_m.x(), st.touchdown->pose.p_inertial_m.y(),
          st.touchdown->pose.p_inertial_m.z()}},
        {"vertical_speed_mps", st.touchdown->vertical_speed_mps},
        {"hazard", st.touchdown->hazard},
        {"footprint_slope_deg", RadToDeg(st.touchdown->footprint_slope_rad)},
        {"footprint_roughness_m", st.touchdown->footprint_roughness_m},
    };
  }
  return summary;
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(
      argc, argv, kUsage,
      {"world",     "seed",        "start",         "wind",           "turbulence",
       "w20",       "lcm",         "clients",       "client-timeout", "duration",
       "truth-log", "camera-rate", "image-size",    "image-encoding", "jpeg-quality",
       "lighting",  "gps-rate",    "gps-denied-at", "latency",        "summary"},
      {"help", "quiet", "lockstep", "realtime", "no-auto-exposure", "until-landed"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  SimConfig c;
  if (int code = ParseConfig(tool_args.args, &c); code != 0) return code;

  lcm::LCM lcm(c.url);
  if (!lcm.good()) return Fail("--lcm " + c.url + ": LCM could not open the provider");
  std::ofstream truth;
  if (!c.truth_path.empty()) {
    truth.open(c.truth_path, std::ios::binary);
    if (!truth) return Fail("--truth-log " + c.truth_path + ": cannot be written");
    sim::Simulation::WriteTruthHeader(truth);
  }
  const auto wall0 = std::chrono::steady_clock::now();
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto simulation, sim::Simulation::Create(c.world, c.sim),
                             tools::kExitUsage);
  sim::Simulation& s = *simulation;
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto bus, sim_bus::SimBus::Create(&lcm, &s, c.bus),
                             tools::kExitFailure);
  if (c.clients > 0 && !c.realtime) {
    if (!c.quiet)
      std::fprintf(stderr, "palace_sim: waiting for %d client(s) on %s\n", c.clients,
                   c.url.c_str());
    PALACE_TOOL_CHECK(
        bus->server().WaitForClients(c.clients, SecondsToUs(std::max(30.0, c.client_timeout_s))),
        tools::kExitFailure);
  }
  const auto run0 = std::chrono::steady_clock::now();
  const Status flown = Fly(c, s, *bus, lcm, &truth);
  const std::string error = flown.ok() ? "" : flown.error().message;
  if (truth.is_open()) {
    if (flown.ok()) s.WriteTruthRow(truth);  // the final state: rows cover t = 0 .. the end
    truth.flush();
    if (!truth) return Fail("--truth-log " + c.truth_path + ": write failed");
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run0).count();
  const json summary =
      SummaryJson(c, s, *bus, std::chrono::duration<double>(run0 - wall0).count(), wall_s, error);
  std::cout << summary.dump(2) << "\n";
  if (!c.summary_path.empty())
    PALACE_TOOL_CHECK(tools::WriteJsonFile(c.summary_path, summary), tools::kExitFailure);
  if (!flown.ok()) return Fail(error);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  return palace::tools::RunTool("palace_sim", argc, argv, Run);
}
