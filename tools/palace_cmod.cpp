// palace_cmod: inspect, convert and exercise camera-model files.
//
//   palace_cmod info MODEL [--json]
//   palace_cmod convert IN OUT
//   palace_cmod project MODEL      < "x y z" lines   > "u v" lines
//   palace_cmod unproject MODEL    < "u v" lines     > "x y z" unit rays
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "palace/camera/model_conversion.hpp"
#include "palace/camera/model_io.hpp"

namespace {

using palace::tools::Fail;
using palace::tools::kExitFailure;
using palace::tools::kExitUsage;

using palace::camera::CameraModel;

constexpr const char* kUsage = R"(usage: palace_cmod COMMAND ...

Inspect, convert and exercise camera models (JPL CAHV/CAHVOR text, palace YAML, Tsai YAML).

commands:
  info MODEL [--json]     print the model's type, size, focal lengths, principal point,
                          field of view and vectors (--json: machine-readable)
  convert IN OUT          convert between forms, chosen by extension:
                          .cahv .cahvor .cmod (JPL text), .yaml .yml (palace YAML).
                          Tsai → CAHVOR fits R and prints the fit error; CAHVOR → .cahv is
                          refused unless the distortion is negligible (< 0.001 px)
  project MODEL           read "x y z" points (metres, model frame) from stdin, one per
                          line, print "u v" pixels; "nan nan" for a point behind the camera
  unproject MODEL [--with-origin]
                          read "u v" pixels from stdin, print the unit ray "x y z" (with
                          --with-origin: "ox oy oz x y z"); "nan nan nan" where undefined

Blank lines and lines starting with '#' on stdin are copied through.
--version prints the sources it was built from.
Exit status: 0 success, 1 bad model or data, 2 bad command line.
)";

bool Project(const CameraModel& model, const Eigen::Vector3d& p, Eigen::Vector2d* q) {
  return std::visit([&](const auto& m) { return m.Project(p, q); }, model);
}

bool Unproject(const CameraModel& model, const Eigen::Vector2d& q, palace::camera::Ray* ray) {
  return std::visit([&](const auto& m) { return m.Unproject(q, ray); }, model);
}

std::string Vec(const Eigen::Vector3d& v) {
  char b[128];
  std::snprintf(b, sizeof(b), "[%.12g, %.12g, %.12g]", v.x(), v.y(), v.z());
  return b;
}

int Info(const CameraModel& model, bool json) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto m, palace::camera::AsCahvor(model), kExitFailure);
  const auto in = m.cahv().Internals();
  const auto size = m.size();
  // Field of view from the rays through the edge midpoints.
  double hfov_deg = NAN, vfov_deg = NAN;
  if (size.known()) {
    palace::camera::Ray l, r, t, b;
    const double w = size.width_px - 1.0, h = size.height_px - 1.0;
    if (m.Unproject({-0.5, h / 2}, &l) && m.Unproject({w + 0.5, h / 2}, &r) &&
        m.Unproject({w / 2, -0.5}, &t) && m.Unproject({w / 2, h + 0.5}, &b)) {
      hfov_deg = std::acos(std::clamp(l.direction.dot(r.direction), -1.0, 1.0)) * 180 / M_PI;
      vfov_deg = std::acos(std::clamp(t.direction.dot(b.direction), -1.0, 1.0)) * 180 / M_PI;
    }
  }
  const char* type = palace::camera::ModelTypeName(model);
  if (json) {
    std::printf("{\n  \"model\": \"%s\",\n  \"width_px\": %d,\n  \"height_px\": %d,\n", type,
                size.width_px, size.height_px);
    std::printf(
        "  \"hs_px\": %.12g,\n  \"hc_px\": %.12g,\n  \"vs_px\": %.12g,\n  \"vc_px\": "
        "%.12g,\n  \"theta_rad\": %.12g,\n",
        in.hs_px, in.hc_px, in.vs_px, in.vc_px, in.theta_rad);
    if (std::isfinite(hfov_deg)) {
      std::printf("  \"hfov_deg\": %.9g,\n  \"vfov_deg\": %.9g,\n", hfov_deg, vfov_deg);
    }
    std::printf(
        "  \"C\": %s,\n  \"A\": %s,\n  \"H\": %s,\n  \"V\": %s,\n  \"O\": %s,\n  \"R\": %s\n}\n",
        Vec(m.C()).c_str(), Vec(m.A()).c_str(), Vec(m.H()).c_str(), Vec(m.V()).c_str(),
        Vec(m.O()).c_str(), Vec(m.R()).c_str());
    return 0;
  }
  std::printf("model        %s\n", type);
  if (size.known()) {
    std::printf("dimensions   %d x %d px\n", size.width_px, size.height_px);
  } else {
    std::printf("dimensions   unknown (no 'Dimensions' line)\n");
  }
  std::printf("focal        Hs %.6f px, Vs %.6f px\n", in.hs_px, in.vs_px);
  std::printf("centre       Hc %.6f px, Vc %.6f px\n", in.hc_px, in.vc_px);
  std::printf("theta        %.6f deg\n", in.theta_rad * 180 / M_PI);
  if (std::isfinite(hfov_deg)) std::printf("fov          %.4f x %.4f deg\n", hfov_deg, vfov_deg);
  std::printf("C            %s m\nA            %s\nH            %s\nV            %s\n",
              Vec(m.C()).c_str(), Vec(m.A()).c_str(), Vec(m.H()).c_str(), Vec(m.V()).c_str());
  if (model.index() != 1) {
    std::printf("O            %s\nR            %s\n", Vec(m.O()).c_str(), Vec(m.R()).c_str());
  }
  return 0;
}

int Convert(const CameraModel& model, const std::string& out_path) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto format, palace::camera::ModelFileFormatFromPath(out_path),
                             kExitUsage);
  CameraModel out = model;
  const bool wants_cahv = out_path.size() > 5 && out_path.substr(out_path.size() - 5) == ".cahv";
  if (format == palace::camera::ModelFileFormat::kJplText) {
    if (const auto* tsai = std::get_if<palace::camera::TsaiModel>(&model)) {
      PALACE_TOOL_ASSIGN_OR_FAIL(const auto converted, palace::camera::TsaiToCahvor(*tsai),
                                 kExitFailure);
      std::fprintf(stderr, "palace_cmod: Tsai -> CAHVOR, largest fit error %.3g px\n",
                   converted.max_error_px);
      out = converted.model;
    }
    if (wants_cahv) {
      if (const auto* cahvor = std::get_if<palace::camera::CahvorModel>(&out)) {
        PALACE_TOOL_ASSIGN_OR_FAIL(out, palace::camera::CahvorToCahv(*cahvor), kExitFailure);
      }
    }
  }
  PALACE_TOOL_CHECK(palace::camera::WriteCameraModel(out, out_path), kExitFailure);
  return 0;
}

// Runs fn on every data line of stdin; copies blank and '#' lines through.
template <typename Fn>
int ForEachLine(int numbers_per_line, Fn fn) {
  std::string line;
  int line_number = 0;
  std::vector<double> v(static_cast<std::size_t>(numbers_per_line));
  while (std::getline(std::cin, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') {
      std::cout << line << "\n";
      continue;
    }
    std::istringstream in(line);
    for (auto& x : v)
      in >> x;
    std::string extra;
    if (in.fail() || (in >> extra)) {
      return Fail("stdin line " + std::to_string(line_number) + ": expected " +
                  std::to_string(numbers_per_line) + " numbers, got '" + line + "'");
    }
    fn(v);
  }
  return 0;
}

// The MODEL every command reads first (args[1]).
int MissingModel(const std::string& command) {
  return Fail(command + ": missing MODEL (see --help)", kExitUsage);
}

int InfoCommand(const std::vector<std::string>& args) {
  if (args.size() < 2) return MissingModel(args[0]);
  PALACE_TOOL_ASSIGN_OR_FAIL(const CameraModel model, palace::camera::ReadCameraModel(args[1]),
                             kExitFailure);
  bool json = false;
  for (std::size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "--json") {
      json = true;
    } else {
      return Fail("info: unknown option '" + args[i] + "'", kExitUsage);
    }
  }
  return Info(model, json);
}

int ConvertCommand(const std::vector<std::string>& args) {
  if (args.size() < 2) return MissingModel(args[0]);
  PALACE_TOOL_ASSIGN_OR_FAIL(const CameraModel model, palace::camera::ReadCameraModel(args[1]),
                             kExitFailure);
  if (args.size() != 3) return Fail("convert: expected IN OUT", kExitUsage);
  return Convert(model, args[2]);
}

int ProjectCommand(const std::vector<std::string>& args) {
  if (args.size() < 2) return MissingModel(args[0]);
  PALACE_TOOL_ASSIGN_OR_FAIL(const CameraModel model, palace::camera::ReadCameraModel(args[1]),
                             kExitFailure);
  if (args.size() != 2) return Fail("project: unexpected argument '" + args[2] + "'", kExitUsage);
  return ForEachLine(3, [&](const std::vector<double>& v) {
    Eigen::Vector2d q;
    if (Project(model, {v[0], v[1], v[2]}, &q)) {
      std::cout << q.x() << " " << q.y() << "\n";
    } else {
      std::cout << "nan nan\n";
    }
  });
}

int UnprojectCommand(const std::vector<std::string>& args) {
  if (args.size() < 2) return MissingModel(args[0]);
  PALACE_TOOL_ASSIGN_OR_FAIL(const CameraModel model, palace::camera::ReadCameraModel(args[1]),
                             kExitFailure);
  bool with_origin = false;
  for (std::size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "--with-origin") {
      with_origin = true;
    } else {
      return Fail("unproject: unknown option '" + args[i] + "'", kExitUsage);
    }
  }
  return ForEachLine(2, [&](const std::vector<double>& v) {
    palace::camera::Ray ray;
    if (Unproject(model, {v[0], v[1]}, &ray)) {
      if (with_origin) {
        std::cout << ray.origin.x() << " " << ray.origin.y() << " " << ray.origin.z() << " ";
      }
      std::cout << ray.direction.x() << " " << ray.direction.y() << " " << ray.direction.z()
                << "\n";
    } else {
      std::cout << (with_origin ? "nan nan nan nan nan nan\n" : "nan nan nan\n");
    }
  });
}

}  // namespace

int Main(int argc, char** argv) {
  std::cout.precision(12);
  return palace::tools::RunSubcommand(argc, argv, kUsage,
                                      {{"info", InfoCommand},
                                       {"convert", ConvertCommand},
                                       {"project", ProjectCommand},
                                       {"unproject", UnprojectCommand}});
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_cmod", argc, argv, Main);
}
