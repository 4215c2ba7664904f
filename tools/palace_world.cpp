// palace_world: make and check simulator world files (random lots, thesis-figure scenes).
//
//   palace_world generate [options] -o lot.yaml     a random parking lot (sim/lot_generator)
//   palace_world thesis NAME -o file.yaml           a scene of a thesis figure
//   palace_world thesis --list
//   palace_world check FILE                         validate a world file
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/lot_generator.hpp"
#include "palace/sim/world.hpp"

namespace {

using palace::tools::Fail;
using palace::tools::kExitFailure;
using palace::tools::kExitUsage;

using nlohmann::json;
using palace::sim::World;

constexpr const char* kUsage = R"(usage: palace_world COMMAND ...

Make and check simulator world files (YAML, docs/simulator.md).

commands:
  generate [options] -o FILE   a random parking lot with safe areas carved out of an
                               obstacle field (see 'palace_world generate --help')
  thesis NAME -o FILE          the scene of a thesis figure; 'thesis --list' names them
  check FILE                   validate a world file and print a JSON summary

--version prints the sources it was built from.
Exit status: 0 success, 1 bad input or failure, 2 bad command line.
)";

constexpr const char* kGenerateUsage = R"(usage: palace_world generate [options] -o FILE

Writes a random parking lot (rows of cars and boxes separated by aisles exactly the obstacle
spacing wide, thesis §4.1.3) and prints a JSON summary: seed, safe areas (centre, diameter),
largest gap, object counts.

options:
  --seed N                 random seed (default 1); same seed, same lot
  --safe-areas N           clear areas carved out of the field, 0..6 (default 1)
  --spacing-m X            aisle width, the largest clear disk in the field (default 1.3)
  --spacing-pct P          the same as a percentage of the lander base (Fig. 4.17: 80..120)
  --base-m X               lander base diameter (default 3.0)
  --safe-diameter-m X      diameter of each safe area (default 6.0; > spacing)
  --field-m X              side of the square obstacle field (default 90)
  --placement-radius-m X   safe-area centres lie within X of the view centre (default 7)
  --lighting L             lighting level 0..1 (default 0.8)
  --car-fraction F         share of row slots holding a car, the rest boxes (default 0.75;
                           0 gives the box field of Figs 4.13, 4.14)
  --texture FILE           a photograph of ground for the ground's texture (any image
                           OpenCV reads, taken as grey; tiled with mirrored repeats)
  --texture-m-per-px M     its scale on the ground (default 0.02)
  -o FILE                  output YAML (required)
)";

constexpr const char* kThesisUsage = R"(usage: palace_world thesis NAME -o FILE
       palace_world thesis --list

Writes the scene of a thesis figure, its camera(s) as viewpoints. --list prints the names
and what each shows.
)";

constexpr const char* kCheckUsage = R"(usage: palace_world check FILE

Validates a world file (every field is checked, see docs/simulator.md) and prints a JSON
summary of its contents; on a bad file prints the error naming the field and exits 1.
)";

bool IsHelp(const std::string& a) {
  return a == "--help" || a == "-h";
}

std::optional<double> ParseNumber(const std::string& text) {
  std::size_t used = 0;
  double x = std::numeric_limits<double>::quiet_NaN();
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<long long> ParseInteger(const std::string& text) {
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return x;
}

json Counts(const World& w) {
  return {{"lines", w.lines.size()},
          {"curbs", w.curbs.size()},
          {"cars", w.cars.size()},
          {"boxes", w.boxes.size()},
          {"ramps", w.ramps.size()},
          {"low_texture", w.low_texture.size()},
          {"viewpoints", w.viewpoints.size()}};
}

json Viewpoints(const World& w) {
  json out = json::array();
  for (const auto& v : w.viewpoints) {
    out.push_back(
        {{"name", v.name},
         {"position_ned_m", {v.position_ned_m.x(), v.position_ned_m.y(), v.position_ned_m.z()}},
         {"attitude_deg",
          {palace::RadToDeg(v.attitude.roll_rad), palace::RadToDeg(v.attitude.pitch_rad),
           palace::RadToDeg(v.attitude.yaw_rad)}},
         {"camera_pitch_deg", palace::RadToDeg(v.camera_pitch_rad)}});
  }
  return out;
}

// The command as typed, with the output path cut to its file name: the comment records how
// the file was made without the maker's directories.
std::string MadeBy(const std::vector<std::string>& args) {
  std::string line = "palace_world";
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool output = i > 0 && args[i - 1] == "-o";
    line += " " + (output ? std::filesystem::path(args[i]).filename().string() : args[i]);
  }
  return line;
}

int WriteWorld(const std::string& path, const std::vector<std::string>& comments,
               const World& world) {
  std::ofstream out(path, std::ios::binary);
  if (out) {
    for (const auto& c : comments)
      out << "# " << c << "\n";
    out << palace::sim::ToYaml(world);
  }
  if (!out) return Fail("cannot write " + path + ": " + std::strerror(errno));
  return 0;
}

struct GenerateArgs {
  palace::sim::LotOptions options;
  std::optional<double> spacing_pct;
  std::string output;
};

// Parses generate's options; on error returns the message (a command-line error).
std::optional<std::string> ParseGenerateArgs(const std::vector<std::string>& args,
                                             GenerateArgs* g) {
  static const std::set<std::string> kFlags = {"-o",
                                               "--seed",
                                               "--safe-areas",
                                               "--spacing-m",
                                               "--spacing-pct",
                                               "--base-m",
                                               "--safe-diameter-m",
                                               "--field-m",
                                               "--placement-radius-m",
                                               "--lighting",
                                               "--car-fraction",
                                               "--texture",
                                               "--texture-m-per-px"};
  bool spacing_m_given = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (!kFlags.count(flag)) return "generate: unknown option '" + flag + "' (see --help)";
    if (i + 1 >= args.size()) return "generate: " + flag + " needs a value (see --help)";
    const std::string& value = args[++i];
    if (flag == "-o") {
      g->output = value;
      continue;
    }
    if (flag == "--texture") {
      auto image = palace::sim::ResolveGroundImagePath(value);
      if (!image) return "generate: --texture: " + image.error().message;
      g->options.ground_texture_image = *image;
      continue;
    }
    if (flag == "--seed" || flag == "--safe-areas") {
      const auto n = ParseInteger(value);
      const long long hi = flag == "--seed" ? 4294967295LL : 1000LL;
      if (!n || *n < 0 || *n > hi) {
        return "generate: " + flag + " needs an integer in [0, " + std::to_string(hi) + "], got '" +
               value + "'";
      }
      if (flag == "--seed") {
        g->options.seed = static_cast<std::uint32_t>(*n);
      } else {
        g->options.safe_areas = static_cast<int>(*n);
      }
      continue;
    }
    const auto x = ParseNumber(value);
    if (!x) return "generate: " + flag + " needs a finite number, got '" + value + "'";
    auto& o = g->options;
    if (flag == "--spacing-m") {
      o.obstacle_spacing_m = *x;
      spacing_m_given = true;
    } else if (flag == "--spacing-pct") {
      g->spacing_pct = *x;
    } else if (flag == "--base-m") {
      o.lander_base_m = *x;
    } else if (flag == "--safe-diameter-m") {
      o.safe_area_diameter_m = *x;
    } else if (flag == "--field-m") {
      o.field_size_m = *x;
    } else if (flag == "--placement-radius-m") {
      o.placement_radius_m = *x;
    } else if (flag == "--car-fraction") {
      o.car_fraction = *x;
    } else if (flag == "--texture-m-per-px") {
      o.ground_texture_m_per_px = *x;
    } else {
      o.lighting_level = *x;
    }
  }
  if (spacing_m_given && g->spacing_pct) {
    return std::string("generate: give --spacing-m or --spacing-pct, not both");
  }
  // Multiply first: 110 % of 3 m is then exactly the double nearest 3.3.
  if (g->spacing_pct) {
    g->options.obstacle_spacing_m = *g->spacing_pct * g->options.lander_base_m / 100.0;
  }
  if (g->output.empty()) return std::string("generate: missing -o FILE (see --help)");
  return std::nullopt;
}

int Generate(const std::vector<std::string>& args) {
  if (args.size() > 1 && IsHelp(args[1])) {
    std::cout << kGenerateUsage;
    return 0;
  }
  GenerateArgs g;
  if (const auto error = ParseGenerateArgs(args, &g)) return Fail(*error, 2);
  // Every option error is a value given on the command line.
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const auto lot, palace::sim::GenerateParkingLot(g.options),
                                     kExitUsage, "generate");
  std::vector<std::string> comments = {"made by: " + MadeBy(args)};
  json areas = json::array();
  for (const auto& a : lot.safe_areas) {
    areas.push_back(
        {{"center_ne_m", {a.center_ne_m.x(), a.center_ne_m.y()}}, {"diameter_m", a.diameter_m}});
    comments.push_back("safe area: centre_ne_m [" + std::to_string(a.center_ne_m.x()) + ", " +
                       std::to_string(a.center_ne_m.y()) + "], diameter_m " +
                       std::to_string(a.diameter_m));
  }
  if (const int rc = WriteWorld(g.output, comments, lot.world); rc != 0) return rc;
  const json summary = {{"output", g.output},
                        {"seed", g.options.seed},
                        {"lander_base_m", g.options.lander_base_m},
                        {"obstacle_spacing_m", g.options.obstacle_spacing_m},
                        {"largest_gap_m", lot.largest_gap_m},
                        {"safe_areas", areas},
                        {"counts", Counts(lot.world)}};
  std::cout << summary.dump(2) << "\n";
  return 0;
}

int Thesis(const std::vector<std::string>& args) {
  if (args.size() > 1 && IsHelp(args[1])) {
    std::cout << kThesisUsage;
    return 0;
  }
  if (args.size() == 2 && args[1] == "--list") {
    for (const auto& name : palace::sim::ThesisSceneNames())
      std::cout << name << "\t" << palace::sim::ThesisSceneCaption(name) << "\n";
    return 0;
  }
  if (args.size() != 4 || args[2] != "-o") return Fail("thesis: expected NAME -o FILE", 2);
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const World world, palace::sim::ThesisScene(args[1]),
                                     kExitUsage, "thesis");
  const std::vector<std::string> comments = {"made by: " + MadeBy(args),
                                             palace::sim::ThesisSceneCaption(args[1])};
  return WriteWorld(args[3], comments, world);
}

int Check(const std::vector<std::string>& args) {
  if (args.size() > 1 && IsHelp(args[1])) {
    std::cout << kCheckUsage;
    return 0;
  }
  if (args.size() != 2) return Fail("check: expected one FILE", 2);
  PALACE_TOOL_ASSIGN_OR_FAIL(const World world, palace::sim::ReadWorld(args[1]), kExitFailure);
  const json summary = {{"file", args[1]},
                        {"name", world.name},
                        {"ground_size_m", {world.ground.size_m.x(), world.ground.size_m.y()}},
                        {"lighting_level", world.lighting.level},
                        {"counts", Counts(world)},
                        {"viewpoints", Viewpoints(world)}};
  std::cout << summary.dump(2) << "\n";
  return 0;
}

}  // namespace

int Main(int argc, char** argv) {
  return palace::tools::RunSubcommand(
      argc, argv, kUsage, {{"generate", Generate}, {"thesis", Thesis}, {"check", Check}});
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_world", argc, argv, Main);
}
