#include "palace/camera/model_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "palace/camera/model_conversion.hpp"

namespace palace::camera {
namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Parses exactly n finite numbers separated by white space.
std::optional<std::vector<double>> ParseNumbers(const std::string& text, int n) {
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      return std::nullopt;
    }
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != n) return std::nullopt;
  return values;
}

std::string FormatVector(const char* key, const Eigen::Vector3d& v) {
  char line[160];
  std::snprintf(line, sizeof(line), "%s = %20.12f %20.12f %20.12f\n", key, v.x(), v.y(), v.z());
  return line;
}

std::string FormatScalar(const char* key, double v) {
  char line[96];
  std::snprintf(line, sizeof(line), "%s = %.12f\n", key, v);
  return line;
}

Status WriteText(const std::string& text, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    return MakeError(ErrorCode::kIoError,
                     "cannot open " + path + " for writing: " + std::strerror(errno));
  }
  out << text;
  out.close();
  if (!out) return MakeError(ErrorCode::kIoError, "writing " + path + " failed");
  return Status::Ok();
}

std::string EndsWithLower(const std::string& path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// ---- YAML helpers ----

Expected<Eigen::Vector3d> YamlVector3(const YAML::Node& node, const std::string& key) {
  const YAML::Node v = node[key];
  if (!v) return MakeError(ErrorCode::kParseError, "missing key '" + key + "'");
  if (!v.IsSequence() || v.size() != 3) {
    return MakeError(ErrorCode::kParseError, "'" + key + "' must be a list of 3 numbers");
  }
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    try {
      out(i) = v[static_cast<std::size_t>(i)].as<double>();
    } catch (const YAML::Exception&) {
      return MakeError(ErrorCode::kParseError,
                       "'" + key + "' element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(out(i))) {
      return MakeError(ErrorCode::kParseError, "'" + key + "' is not finite");
    }
  }
  return out;
}

Expected<double> YamlScalar(const YAML::Node& node, const std::string& key) {
  const YAML::Node v = node[key];
  if (!v) return MakeError(ErrorCode::kParseError, "missing key '" + key + "'");
  double out = 0;
  try {
    out = v.as<double>();
  } catch (const YAML::Exception&) {
    return MakeError(ErrorCode::kParseError, "'" + key + "' is not a number");
  }
  if (!std::isfinite(out)) return MakeError(ErrorCode::kParseError, "'" + key + "' is not finite");
  return out;
}

std::string DimensionsLimitText(double width, double height) {
  std::ostringstream s;
  s << "'Dimensions' " << width << " x " << height << " is beyond palace's image limits ("
    << kMaxImageSidePx << " px a side, " << kMaxImagePixels << " pixels)";
  return s.str();
}

Expected<ImageSize> YamlDimensions(const YAML::Node& node) {
  const YAML::Node v = node["dimensions"];
  if (!v) return ImageSize{};
  if (!v.IsSequence() || v.size() != 2) {
    return MakeError(ErrorCode::kParseError, "'dimensions' must be [width, height]");
  }
  ImageSize size;
  try {
    size.width_px = v[0].as<int>();
    size.height_px = v[1].as<int>();
  } catch (const YAML::Exception&) {
    return MakeError(ErrorCode::kParseError, "'dimensions' must be two integers");
  }
  if (size.width_px <= 0 || size.height_px <= 0) {
    return MakeError(ErrorCode::kParseError, "'dimensions' must be positive");
  }
  if (size.width_px > kMaxImageSidePx || size.height_px > kMaxImageSidePx ||
      std::int64_t{size.width_px} * size.height_px > kMaxImagePixels) {
    return MakeError(ErrorCode::kParseError, DimensionsLimitText(size.width_px, size.height_px));
  }
  return size;
}

Status CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      return MakeError(ErrorCode::kParseError,
                       "unknown key '" + key + "' (expected one of: " + list + ")");
    }
  }
  return Status::Ok();
}

void EmitVector(YAML::Emitter& out, const char* key, const Eigen::Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z()
      << YAML::EndSeq;
}

Expected<CameraModel> ParseYamlNode(const YAML::Node& root) {
  if (!root.IsMap()) return MakeError(ErrorCode::kParseError, "the document is not a map");
  if (!root["model"]) return MakeError(ErrorCode::kParseError, "missing key 'model'");
  const std::string type = root["model"].as<std::string>();
  auto size = YamlDimensions(root);
  if (!size) return size.error();
  if (type == "CAHV" || type == "CAHVOR") {
    const bool with_or = type == "CAHVOR";
    std::set<std::string> allowed{"model", "dimensions", "C", "A", "H", "V"};
    if (with_or) allowed.insert({"O", "R"});
    PALACE_RETURN_IF_ERROR(CheckKeys(root, allowed));
    auto C = YamlVector3(root, "C");
    if (!C) return C.error();
    auto A = YamlVector3(root, "A");
    if (!A) return A.error();
    auto H = YamlVector3(root, "H");
    if (!H) return H.error();
    auto V = YamlVector3(root, "V");
    if (!V) return V.error();
    const CahvModel cahv(*C, *A, *H, *V, *size);
    if (!with_or) return CameraModel(cahv);
    auto O = YamlVector3(root, "O");
    if (!O) return O.error();
    auto R = YamlVector3(root, "R");
    if (!R) return R.error();
    return CameraModel(CahvorModel(cahv, *O, *R));
  }
  if (type == "TSAI") {
    PALACE_RETURN_IF_ERROR(
        CheckKeys(root, {"model", "dimensions", "fx_px", "fy_px", "skew_px", "cx_px", "cy_px",
                         "kappa", "R_camera_from_world", "t_camera_from_world_m"}));
    TsaiModel t;
    t.size = *size;
    const struct {
      const char* key;
      double* field;
    } scalars[] = {{"fx_px", &t.fx_px}, {"fy_px", &t.fy_px}, {"skew_px", &t.skew_px},
                   {"cx_px", &t.cx_px}, {"cy_px", &t.cy_px}, {"kappa", &t.kappa}};
    for (const auto& [key, field] : scalars) {
      auto v = YamlScalar(root, key);
      if (!v) return v.error();
      *field = *v;
    }
    const YAML::Node R = root["R_camera_from_world"];
    if (!R || !R.IsSequence() || R.size() != 9) {
      return MakeError(ErrorCode::kParseError,
                       "'R_camera_from_world' must be a list of 9 numbers (row-major)");
    }
    for (int i = 0; i < 9; ++i) {
      try {
        t.T_camera_from_world.R(i / 3, i % 3) = R[static_cast<std::size_t>(i)].as<double>();
      } catch (const YAML::Exception&) {
        return MakeError(ErrorCode::kParseError, "'R_camera_from_world' has a non-number");
      }
    }
    auto tvec = YamlVector3(root, "t_camera_from_world_m");
    if (!tvec) return tvec.error();
    t.T_camera_from_world.t = *tvec;
    return CameraModel(t);
  }
  return MakeError(ErrorCode::kParseError,
                   "'model' is '" + type + "'; expected CAHV, CAHVOR or TSAI");
}

}  // namespace

const char* ModelTypeName(const CameraModel& model) {
  switch (model.index()) {
    case 0:
      return "TSAI";
    case 1:
      return "CAHV";
    default:
      return "CAHVOR";
  }
}

ImageSize ModelSize(const CameraModel& model) {
  return std::visit(
      [](const auto& m) -> ImageSize {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, TsaiModel>) {
          return m.size;
        } else {
          return m.size();
        }
      },
      model);
}

Status ValidateModel(const CameraModel& model) {
  return std::visit([](const auto& m) { return m.Validate(); }, model);
}

Expected<ModelFileFormat> ModelFileFormatFromPath(const std::string& path) {
  const std::string ext = EndsWithLower(path);
  if (ext == ".cahv" || ext == ".cahvor" || ext == ".cmod") return ModelFileFormat::kJplText;
  if (ext == ".yaml" || ext == ".yml") return ModelFileFormat::kYaml;
  return MakeError(ErrorCode::kInvalidArgument,
                   path + ": unknown model file extension '" + ext +
                       "' (expected .cahv, .cahvor, .cmod, .yaml or .yml)");
}

Expected<CameraModel> ParseJplText(const std::string& text, const std::string& source_name) {
  std::map<std::string, std::vector<double>> values;
  std::istringstream in(text);
  std::string raw;
  int line_number = 0;
  const std::map<std::string, int> known{{"C", 3}, {"A", 3}, {"H", 3}, {"V", 3},
                                         {"O", 3}, {"R", 3}, {"E", 3}, {"Dimensions", 2}};
  while (std::getline(in, raw)) {
    ++line_number;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;  // free comment
    const std::string key = Trim(line.substr(0, eq));
    const auto it = known.find(key);
    if (it == known.end()) continue;  // Hs, Hc, Vs, Vc, Theta, Model, S, ...
    const auto numbers = ParseNumbers(line.substr(eq + 1), it->second);
    const std::string where = source_name + ": line " + std::to_string(line_number);
    if (!numbers) {
      return MakeError(ErrorCode::kParseError,
                       where + ": '" + key + "' needs " + std::to_string(it->second) +
                           " finite numbers, got '" + Trim(line.substr(eq + 1)) + "'");
    }
    if (values.count(key)) {
      return MakeError(ErrorCode::kParseError, where + ": '" + key + "' given twice");
    }
    values[key] = *numbers;
  }
  if (values.count("E")) {
    return MakeError(ErrorCode::kUnsupported,
                     source_name + ": CAHVORE models (an 'E' line) are not supported");
  }
  for (const char* key : {"C", "A", "H", "V"}) {
    if (!values.count(key)) {
      return MakeError(ErrorCode::kParseError,
                       source_name + ": missing '" + key + " = x y z' line");
    }
  }
  if (values.count("O") != values.count("R")) {
    return MakeError(ErrorCode::kParseError,
                     source_name + ": a CAHVOR model needs both 'O' and 'R' lines");
  }
  auto vec = [&](const char* key) {
    const auto& v = values.at(key);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  ImageSize size;
  if (values.count("Dimensions")) {
    const auto& d = values.at("Dimensions");
    if (d[0] <= 0 || d[1] <= 0 || d[0] != std::floor(d[0]) || d[1] != std::floor(d[1])) {
      return MakeError(ErrorCode::kParseError,
                       source_name + ": 'Dimensions' must be two positive integers");
    }
    if (d[0] > kMaxImageSidePx || d[1] > kMaxImageSidePx || d[0] * d[1] > kMaxImagePixels)
      return MakeError(ErrorCode::kParseError,
                       source_name + ": " + DimensionsLimitText(d[0], d[1]));
    size = {static_cast<int>(d[0]), static_cast<int>(d[1])};
  }
  const CahvModel cahv(vec("C"), vec("A"), vec("H"), vec("V"), size);
  CameraModel model = cahv;
  if (values.count("O")) model = CahvorModel(cahv, vec("O"), vec("R"));
  if (Status s = ValidateModel(model); !s) return s.error().WithContext(source_name);
  return model;
}

Expected<std::string> ToJplText(const CameraModel& model) {
  const CahvModel* cahv = nullptr;
  const CahvorModel* cahvor = std::get_if<CahvorModel>(&model);
  if (cahvor != nullptr) {
    cahv = &cahvor->cahv();
  } else if (const auto* c = std::get_if<CahvModel>(&model)) {
    cahv = c;
  } else {
    return MakeError(ErrorCode::kUnsupported,
                     "a Tsai model has no JPL text form; convert it to CAHVOR first");
  }
  std::string out = "# camera model written by palace\n";
  if (cahv->size().known()) {
    out += "Dimensions = " + std::to_string(cahv->size().width_px) + " " +
           std::to_string(cahv->size().height_px) + "\n";
  }
  out += cahvor ? "Model = CAHVOR = perspective, distortion\n"
                : "Model = CAHV = perspective, linear\n";
  out += FormatVector("C", cahv->C());
  out += FormatVector("A", cahv->A());
  out += FormatVector("H", cahv->H());
  out += FormatVector("V", cahv->V());
  if (cahvor) {
    out += FormatVector("O", cahvor->O());
    out += FormatVector("R", cahvor->R());
  }
  const CahvInternals in = cahv->Internals();
  out += FormatScalar("Hs", in.hs_px);
  out += FormatScalar("Hc", in.hc_px);
  out += FormatScalar("Vs", in.vs_px);
  out += FormatScalar("Vc", in.vc_px);
  char theta[96];
  std::snprintf(theta, sizeof(theta), "Theta = %.12f (%.6f deg)\n", in.theta_rad,
                in.theta_rad * 180.0 / kPi);
  out += theta;
  return out;
}

Expected<CameraModel> ParseYaml(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kParseError, source_name + ": " + e.what());
  }
  Expected<CameraModel> model = MakeError(ErrorCode::kParseError, "");
  try {
    model = ParseYamlNode(root);
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kParseError, source_name + ": " + e.what());
  }
  if (!model) return model.error().WithContext(source_name);
  if (Status s = ValidateModel(*model); !s) return s.error().WithContext(source_name);
  return model;
}

std::string ToYaml(const CameraModel& model) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << ModelTypeName(model);
  const ImageSize size = ModelSize(model);
  if (size.known()) {
    out << YAML::Key << "dimensions" << YAML::Value << YAML::Flow << YAML::BeginSeq << size.width_px
        << size.height_px << YAML::EndSeq;
  }
  if (const auto* t = std::get_if<TsaiModel>(&model)) {
    out << YAML::Key << "fx_px" << YAML::Value << t->fx_px;
    out << YAML::Key << "fy_px" << YAML::Value << t->fy_px;
    out << YAML::Key << "skew_px" << YAML::Value << t->skew_px;
    out << YAML::Key << "cx_px" << YAML::Value << t->cx_px;
    out << YAML::Key << "cy_px" << YAML::Value << t->cy_px;
    out << YAML::Key << "kappa" << YAML::Value << t->kappa;
    out << YAML::Key << "R_camera_from_world" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < 9; ++i)
      out << t->T_camera_from_world.R(i / 3, i % 3);
    out << YAML::EndSeq;
    EmitVector(out, "t_camera_from_world_m", t->T_camera_from_world.t);
  } else {
    const CahvorModel* cahvor = std::get_if<CahvorModel>(&model);
    const CahvModel& cahv = cahvor ? cahvor->cahv() : std::get<CahvModel>(model);
    EmitVector(out, "C", cahv.C());
    EmitVector(out, "A", cahv.A());
    EmitVector(out, "H", cahv.H());
    EmitVector(out, "V", cahv.V());
    if (cahvor) {
      EmitVector(out, "O", cahvor->O());
      EmitVector(out, "R", cahvor->R());
    }
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Expected<CameraModel> ReadCameraModel(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return MakeError(ErrorCode::kIoError, path + ": is a directory, not a camera model file");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return MakeError(ErrorCode::kIoError, "cannot open " + path + ": " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return MakeError(ErrorCode::kIoError, "reading " + path + " failed");
  // An unfamiliar extension (".txt") is read by content: palace YAML has a 'model:' key.
  auto format = ModelFileFormatFromPath(path);
  const bool yaml = format ? *format == ModelFileFormat::kYaml
                           : text.str().rfind("model:", 0) == 0 ||
                                 text.str().find("\nmodel:") != std::string::npos;
  return yaml ? ParseYaml(text.str(), path) : ParseJplText(text.str(), path);
}

Status WriteCameraModel(const CameraModel& model, const std::string& path) {
  auto format = ModelFileFormatFromPath(path);
  if (!format) return format.error();
  if (*format == ModelFileFormat::kYaml) return WriteText(ToYaml(model), path);
  auto text = ToJplText(model);
  if (!text) return text.error().WithContext(path);
  return WriteText(*text, path);
}

Expected<CahvorModel> AsCahvor(const CameraModel& model) {
  if (const auto* m = std::get_if<CahvorModel>(&model)) return *m;
  if (const auto* m = std::get_if<CahvModel>(&model)) return CahvorModel(*m);
  auto converted = TsaiToCahvor(std::get<TsaiModel>(model));
  if (!converted) return converted.error();
  return converted->model;
}

Expected<CahvorModel> ReadCahvorModel(const std::string& path) {
  auto model = ReadCameraModel(path);
  if (!model) return model.error();
  auto cahvor = AsCahvor(*model);
  if (!cahvor) return cahvor.error().WithContext(path);
  return cahvor;
}

}  // namespace palace::camera
