// palace_trajectory: write pose trajectories (CSV) for palace_render sequences.
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/sim/trajectory.hpp"

namespace {

using namespace palace;
using tools::Fail;
using namespace palace::sim;

constexpr const char* kUsage = R"(usage: palace_trajectory hover|glide [options] -o FILE.csv

Write a pose trajectory (t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg: helicopter body
in the inertial NED frame, eq. 2.11) for palace_render --trajectory.

hover: station keeping with turbulence-like motion (thesis 4.2.2)
  --center N,E,D        hover point (default 0,0,-12)
  --yaw DEG             heading (default 0)
  --duration S          (default 20)
glide: descent along a straight glide slope toward a point, facing it (thesis 4.2.3)
  --start N,E,D         start (default -17.3,0,-30); only its direction from the target and
                        its height are used
  --target N,E          ground point approached (default 0,0)
  --slope DEG           glide slope below horizontal (default 60: along a -60 deg camera)
  --speed M/S           (default 2)
  --final-height M      end height above the ground (default 3)
both:
  --rate HZ             samples per second (default 10)
  --turbulence LEVEL    0 calm, 1 medium (0.25 m, 1.5 deg), 2 high (default 1)
  --seed N              (default 1): the same seed, the same trajectory
  -o, --output FILE     the CSV to write
  -h, --help
  --version
Exit status: 0 success, 1 bad input or failure, 2 bad command line.
)";

// A point the helicopter can fly: within 100 km of the origin, above the ground and at most
// 10 km up (the message names the option and echoes it as given).
std::optional<std::string> UnflyablePoint(const std::string& option, const std::vector<double>& ned,
                                          const std::string& given) {
  if (std::abs(ned[0]) <= 1e5 && std::abs(ned[1]) <= 1e5 && ned[2] < 0 && ned[2] >= -1e4)
    return std::nullopt;
  return "--" + option + ": N and E within 100 km, D in [-10000, 0) m (above the ground), got '" +
         given + "'";
}

int Run(int argc, char** argv) {
  PALACE_TOOL_ASSIGN_OR_FAIL(
      const tools::CliArgs args,
      tools::CliArgs::Parse(argc, argv,
                            {"center", "yaw", "duration", "start", "target", "slope", "speed",
                             "final-height", "rate", "turbulence", "seed", "output"},
                            {"help"}),
      tools::kExitUsage);
  if (args.Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.positional().size() != 1) return Fail("give one command: hover or glide", 2);
  const std::string command = args.positional()[0];
  if (command != "hover" && command != "glide") return Fail("unknown command '" + command + "'", 2);
  if (!args.Has("output")) return Fail("an output file is required (-o FILE.csv)", 2);
  auto rate = args.Number("rate", 10, 0.1, 1000);
  auto level = args.Number("turbulence", 1, 0, 5);
  auto seed = args.Number("seed", 1, 0, 1e15);
  for (const auto* e : {&rate, &level, &seed})
    if (!*e) return Fail(e->error().message, 2);
  Turbulence turbulence;
  turbulence.level = *level;
  Expected<Trajectory> trajectory = Trajectory{};
  if (command == "hover") {
    HoverOptions o;
    if (args.Has("center")) {
      PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> c, args.Numbers("center", 3),
                                 tools::kExitUsage);
      if (auto why = UnflyablePoint("center", c, args.Get("center"))) return Fail(*why, 2);
      o.center_ned_m = Eigen::Vector3d(c[0], c[1], c[2]);
    }
    PALACE_TOOL_ASSIGN_OR_FAIL(const double yaw_deg, args.Number("yaw", 0, -360, 360),
                               tools::kExitUsage);
    PALACE_TOOL_ASSIGN_OR_FAIL(o.duration_s, args.Number("duration", 20, 0.01, 3600),
                               tools::kExitUsage);
    o.yaw_rad = DegToRad(yaw_deg);
    o.rate_hz = *rate;
    o.turbulence = turbulence;
    o.seed = static_cast<std::uint64_t>(*seed);
    trajectory = HoverTrajectory(o);
  } else {
    GlideOptions o;
    if (args.Has("start")) {
      PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> c, args.Numbers("start", 3),
                                 tools::kExitUsage);
      if (auto why = UnflyablePoint("start", c, args.Get("start"))) return Fail(*why, 2);
      o.start_ned_m = Eigen::Vector3d(c[0], c[1], c[2]);
    }
    if (args.Has("target")) {
      PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> c, args.Numbers("target", 2),
                                 tools::kExitUsage);
      o.target_ne_m = Eigen::Vector2d(c[0], c[1]);
    }
    auto slope = args.Number("slope", 60, 1, 90);
    auto speed = args.Number("speed", 2, 0.01, 30);
    auto final_height = args.Number("final-height", 3, 0.1, 1000);
    for (const auto* e : {&slope, &speed, &final_height})
      if (!*e) return Fail(e->error().message, 2);
    o.glide_slope_rad = DegToRad(*slope);
    o.speed_mps = *speed;
    o.final_height_m = *final_height;
    o.rate_hz = *rate;
    o.turbulence = turbulence;
    o.seed = static_cast<std::uint64_t>(*seed);
    trajectory = GlideSlopeTrajectory(o);
  }
  PALACE_TOOL_ASSIGN_OR_FAIL(const Trajectory samples, std::move(trajectory), tools::kExitFailure);
  std::ofstream out(args.Get("output"));
  out << TrajectoryToCsv(samples);
  if (!out) return Fail(args.Get("output") + ": cannot write");
  std::cout << "{\"frames\": " << samples.size() << ", \"duration_s\": " << samples.back().t_s
            << "}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_trajectory", argc, argv, Run);
}
