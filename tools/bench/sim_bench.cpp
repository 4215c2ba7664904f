// palace_bench_sim: the flying simulator's speed — a 3-minute lock-step mission with
// stereo pairs at 10 Hz, palace_sim and palace_fly's flier in one process on memq://, at
// 320×240 and 640×480 on the bundled parking lot, and the time split (render, dynamics,
// sensors, bus). Targets: ≥ 5× real time at 320×240, ≥ 1× at 640×480 (software GL).
//
//   palace_bench_sim [--sizes 320x240,640x480] [--duration-s 180] [--json FILE] [--version]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/sim_bus/sim_bus.hpp"
#include "palace/sim_bus/waypoint_flier.hpp"

namespace {

using namespace palace;
using json = nlohmann::json;

// Take-off, a 30 m square at 12 m with a hover at each corner, and a long hold: the mission
// outlasts any --duration-s up to 6 min; the run is cut at the duration.
constexpr const char* kPlan = "30,0,-12,0,5\n30,30,-12,90,5\n0,30,-12,180,5\n0,0,-12,270,400\n";

struct Result {
  std::string size;
  double sim_s = 0, wall_s = 0, render_s = 0, dynamics_s = 0, sensors_s = 0, publish_s = 0,
         wait_s = 0;
  long long frames = 0;
};

Expected<Result> RunMission(const sim::World& world, int width, int height, double duration_s) {
  auto rig = sim::DefaultStereoRigOfSize(width, height);
  if (!rig) return rig.error();
  sim::SimulationOptions o;
  o.seed = 1;
  o.rig = *rig;
  o.wind.steady_inertial_mps = Eigen::Vector3d(0, 3, 0);
  o.wind.level = sim::TurbulenceLevel::kLight;
  o.wind.w20_override_mps = 2.25;
  lcm::LCM lcm("memq://");
  if (!lcm.good()) return MakeError(ErrorCode::kFailedPrecondition, "memq:// LCM failed");
  auto simulation = sim::Simulation::Create(world, o);
  if (!simulation) return simulation.error();
  auto bus = sim_bus::SimBus::Create(&lcm, simulation->get(), sim_bus::SimBusOptions{});
  if (!bus) return bus.error();
  auto plan = sim_bus::ParseFlightPlan(kPlan, "bench plan");
  if (!plan) return plan.error();
  auto flier = sim_bus::WaypointFlier::Create(&lcm, *plan, sim_bus::FlierOptions{});
  if (!flier) return flier.error();
  PALACE_RETURN_IF_ERROR((*bus)->server().WaitForClients(1, 5'000'000));
  sim::Simulation& s = **simulation;
  const TimeUs end_us = SecondsToUs(duration_s);
  const auto t0 = std::chrono::steady_clock::now();
  TimeUs next_progress_us = 30'000'000;
  while (s.t_us() < end_us) {
    PALACE_RETURN_IF_ERROR((*bus)->RunStep());
    if ((*flier)->result().failed)
      return MakeError(ErrorCode::kNumericalFailure,
                       "the mission failed: " + (*flier)->result().failure);
    if (s.t_us() >= next_progress_us) {
      next_progress_us += 30'000'000;
      std::fprintf(stderr, "palace_bench_sim: %dx%d: %.0f s simulated\n", width, height,
                   UsToSeconds(s.t_us()));
    }
  }
  Result r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.size = std::to_string(width) + "x" + std::to_string(height);
  r.sim_s = UsToSeconds(s.t_us());
  r.render_s = s.timing().render_us * 1e-6;
  r.dynamics_s = s.timing().dynamics_us * 1e-6;
  r.sensors_s = s.timing().sensors_us * 1e-6;
  r.publish_s = (*bus)->timing().publish_us * 1e-6;
  r.wait_s = (*bus)->timing().wait_us * 1e-6;
  r.frames = (*bus)->published_frames();
  return r;
}

constexpr const char* kUsage =
    "usage: palace_bench_sim [--sizes 320x240,640x480] [--duration-s 180] [--json FILE] "
    "[--version]\n\nA lock-step mission (take-off, 30 m square, hold) with stereo at 10 Hz on "
    "memq://, timed per image size.\n";

int Run(int argc, char** argv) {
  using tools::Fail;
  auto tool_args =
      tools::ParseToolArgs(argc, argv, kUsage, {"sizes", "duration-s", "json"}, {"help"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  const std::string sizes = args.Get("sizes", "320x240,640x480");
  const std::string json_path = args.Get("json");
  PALACE_TOOL_ASSIGN_OR_FAIL(const double duration_s, args.Number("duration-s", 180, 1, 360),
                             tools::kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(
      const sim::World world,
      sim::ReadWorld(std::string(PALACE_SOURCE_DIR) + "/data/worlds/parking_lot.yaml"),
      tools::kExitFailure);
  json out = {{"version", tools::BuildVersion()},
              {"cores", std::thread::hardware_concurrency()},
              {"duration_s", duration_s},
              {"runs", json::array()}};
  std::printf("%-9s %8s %8s %7s %8s %9s %8s %8s %8s %6s\n", "size", "sim_s", "wall_s", "x_rt",
              "render", "dynamics", "sensors", "publish", "wait", "frames");
  std::stringstream list(sizes);
  std::string item;
  while (std::getline(list, item, ',')) {
    int w = 0, h = 0;
    if (std::sscanf(item.c_str(), "%dx%d", &w, &h) != 2) return Fail("bad size '" + item + "'", 2);
    PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const Result r, RunMission(world, w, h, duration_s),
                                       tools::kExitFailure, item);
    std::printf("%-9s %8.1f %8.2f %7.2f %8.2f %9.2f %8.2f %8.2f %8.2f %6lld\n", r.size.c_str(),
                r.sim_s, r.wall_s, r.sim_s / r.wall_s, r.render_s, r.dynamics_s, r.sensors_s,
                r.publish_s, r.wait_s, r.frames);
    out["runs"].push_back({{"size", r.size},
                           {"sim_s", r.sim_s},
                           {"wall_s", r.wall_s},
                           {"realtime_factor", r.sim_s / r.wall_s},
                           {"frames", r.frames},
                           {"time_split_s",
                            {{"render", r.render_s},
                             {"dynamics", r.dynamics_s},
                             {"sensors", r.sensors_s},
                             {"bus_publish", r.publish_s},
                             {"bus_wait", r.wait_s}}}});
  }
  if (!json_path.empty()) PALACE_TOOL_CHECK(tools::WriteJsonFile(json_path, out), 1);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_bench_sim", argc, argv, Run);
}
