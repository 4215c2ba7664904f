#include "palace/sim/world.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "format_number.hpp"
#include "palace/core/frames.hpp"

namespace palace::sim {
namespace {

// Reads one map of the world file, keeping the key path for messages ("cars[2].size_m").
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path) : m_node(node), m_path(std::move(path)) {}

  Status CheckKeys(const std::set<std::string>& allowed) const {
    if (!m_node.IsMap()) return Fail("", "must be a map");
    for (const auto& kv : m_node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed)
          list += (list.empty() ? "" : ", ") + a;
        return Fail(key, "unknown field (expected one of: " + list + ")");
      }
    }
    return Status::Ok();
  }

  // A number in [lo, hi]; `fallback` when the key is absent (required when nullopt).
  Expected<double> Number(const std::string& key, std::optional<double> fallback, double lo,
                          double hi) const {
    const YAML::Node v = m_node[key];
    if (!v) {
      if (fallback) return *fallback;
      return Fail(key, "missing");
    }
    double x = 0;
    try {
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      return Fail(key, "must be a number");
    }
    if (!std::isfinite(x) || x < lo || x > hi) {
      return Fail(key, "must be in [" + Format(lo) + ", " + Format(hi) + "], got " + Format(x));
    }
    return x;
  }

  Expected<Eigen::VectorXd> Numbers(const std::string& key, int n, std::optional<double> lo,
                                    bool required, const Eigen::VectorXd& fallback) const {
    const YAML::Node v = m_node[key];
    if (!v) {
      if (!required) return fallback;
      return Fail(key, "missing");
    }
    if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
      return Fail(key, "must be a list of " + std::to_string(n) + " numbers");
    }
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) {
      try {
        out(i) = v[static_cast<std::size_t>(i)].as<double>();
      } catch (const YAML::Exception&) {
        return Fail(key, "element " + std::to_string(i) + " is not a number");
      }
      if (!std::isfinite(out(i)) || (lo && out(i) <= *lo)) {
        return Fail(key, "element " + std::to_string(i) + " must be " +
                             (lo ? "finite and > " + Format(*lo) : std::string("finite")) +
                             ", got " + Format(out(i)));
      }
    }
    return out;
  }

  Unexpected Fail(const std::string& key, const std::string& what) const {
    const std::string where = key.empty() ? m_path : (m_path.empty() ? key : m_path + "." + key);
    return MakeError(ErrorCode::kParseError, where + ": " + what);
  }

  const YAML::Node& node() const { return m_node; }

 private:
  static std::string Format(double x) { return internal::FormatNumber(x); }
  YAML::Node m_node;
  std::string m_path;
};

constexpr double kHuge = 1e6;

// Reads a list of objects with one parser per element.
template <typename T, typename Fn>
Status ReadList(const YAML::Node& root, const std::string& key, Fn parse, std::vector<T>* out) {
  const YAML::Node list = root[key];
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return MakeError(ErrorCode::kParseError, key + ": must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader r(list[i], key + "[" + std::to_string(i) + "]");
    auto item = parse(r);
    if (!item) return item.error();
    out->push_back(*item);
  }
  return Status::Ok();
}

Expected<StripSpec> ParseStrip(const MapReader& r, bool raised) {
  PALACE_RETURN_IF_ERROR(
      raised ? r.CheckKeys({"from_ne_m", "to_ne_m", "width_m", "height_m", "albedo"})
             : r.CheckKeys({"from_ne_m", "to_ne_m", "width_m", "albedo"}));
  StripSpec s;
  auto from = r.Numbers("from_ne_m", 2, std::nullopt, true, {});
  if (!from) return from.error();
  auto to = r.Numbers("to_ne_m", 2, std::nullopt, true, {});
  if (!to) return to.error();
  s.from_ne_m = *from;
  s.to_ne_m = *to;
  if ((s.to_ne_m - s.from_ne_m).norm() < 1e-6) return r.Fail("to_ne_m", "equals from_ne_m");
  auto width = r.Number("width_m", raised ? 0.15 : 0.12, 1e-3, 100.0);
  if (!width) return width.error();
  s.width_m = *width;
  if (raised) {
    auto height = r.Number("height_m", 0.15, 1e-3, 10.0);
    if (!height) return height.error();
    s.height_m = *height;
  }
  auto albedo = r.Number("albedo", raised ? 0.55 : 0.85, 0.0, 1.0);
  if (!albedo) return albedo.error();
  s.albedo = *albedo;
  return s;
}

Expected<BoxSpec> ParseBox(const MapReader& r, const Eigen::Vector3d& default_size,
                           double default_albedo) {
  PALACE_RETURN_IF_ERROR(r.CheckKeys({"center_ne_m", "heading_deg", "size_m", "albedo"}));
  BoxSpec b;
  auto c = r.Numbers("center_ne_m", 2, std::nullopt, true, {});
  if (!c) return c.error();
  b.center_ne_m = *c;
  auto heading = r.Number("heading_deg", 0.0, -360.0, 360.0);
  if (!heading) return heading.error();
  b.heading_rad = DegToRad(*heading);
  auto size = r.Numbers("size_m", 3, 0.0, false, default_size);
  if (!size) return size.error();
  b.size_m = *size;
  auto albedo = r.Number("albedo", default_albedo, 0.0, 1.0);
  if (!albedo) return albedo.error();
  b.albedo = *albedo;
  return b;
}

Expected<RampSpec> ParseRamp(const MapReader& r) {
  PALACE_RETURN_IF_ERROR(
      r.CheckKeys({"center_ne_m", "heading_deg", "size_m", "slope_deg", "albedo"}));
  RampSpec s;
  auto c = r.Numbers("center_ne_m", 2, std::nullopt, true, {});
  if (!c) return c.error();
  s.center_ne_m = *c;
  auto heading = r.Number("heading_deg", 0.0, -360.0, 360.0);
  if (!heading) return heading.error();
  s.heading_rad = DegToRad(*heading);
  auto size = r.Numbers("size_m", 2, 0.0, false, Eigen::Vector2d(6.0, 3.0));
  if (!size) return size.error();
  s.size_m = *size;
  auto slope = r.Number("slope_deg", std::nullopt, 0.0, 60.0);
  if (!slope) return slope.error();
  s.slope_rad = DegToRad(*slope);
  auto albedo = r.Number("albedo", 0.4, 0.0, 1.0);
  if (!albedo) return albedo.error();
  s.albedo = *albedo;
  return s;
}

Expected<PatchSpec> ParsePatch(const MapReader& r) {
  PALACE_RETURN_IF_ERROR(r.CheckKeys({"center_ne_m", "heading_deg", "size_m", "albedo"}));
  PatchSpec p;
  auto c = r.Numbers("center_ne_m", 2, std::nullopt, true, {});
  if (!c) return c.error();
  p.center_ne_m = *c;
  auto heading = r.Number("heading_deg", 0.0, -360.0, 360.0);
  if (!heading) return heading.error();
  p.heading_rad = DegToRad(*heading);
  auto size = r.Numbers("size_m", 2, 0.0, true, {});
  if (!size) return size.error();
  p.size_m = *size;
  auto albedo = r.Number("albedo", 0.6, 0.0, 1.0);
  if (!albedo) return albedo.error();
  p.albedo = *albedo;
  return p;
}

Expected<ViewpointSpec> ParseViewpoint(const MapReader& r) {
  PALACE_RETURN_IF_ERROR(
      r.CheckKeys({"name", "position_ned_m", "attitude_deg", "camera_pitch_deg"}));
  ViewpointSpec v;
  const YAML::Node name = r.node()["name"];
  if (!name) return r.Fail("name", "missing");
  if (!name.IsScalar()) return r.Fail("name", "must be a string");
  v.name = name.as<std::string>();
  auto position = r.Numbers("position_ned_m", 3, std::nullopt, true, {});
  if (!position) return position.error();
  v.position_ned_m = *position;
  auto attitude = r.Numbers("attitude_deg", 3, std::nullopt, false, Eigen::Vector3d::Zero());
  if (!attitude) return attitude.error();
  v.attitude = {DegToRad((*attitude)(0)), DegToRad((*attitude)(1)), DegToRad((*attitude)(2))};
  auto pitch = r.Number("camera_pitch_deg", -60.0, -90.0, 90.0);
  if (!pitch) return pitch.error();
  v.camera_pitch_rad = DegToRad(*pitch);
  return v;
}

Expected<World> ParseRoot(const YAML::Node& root) {
  const MapReader r(root, "");
  PALACE_RETURN_IF_ERROR(r.CheckKeys({"name", "ground", "lighting", "lines", "curbs", "cars",
                                      "boxes", "ramps", "low_texture", "viewpoints"}));
  World w;
  if (root["name"]) w.name = root["name"].as<std::string>();
  if (const YAML::Node g = root["ground"]) {
    const MapReader gr(g, "ground");
    PALACE_RETURN_IF_ERROR(
        gr.CheckKeys({"size_m", "texture_seed", "albedo", "texture_image", "texture_m_per_px"}));
    auto size = gr.Numbers("size_m", 2, 0.0, false, w.ground.size_m);
    if (!size) return size.error();
    w.ground.size_m = *size;
    auto seed = gr.Number("texture_seed", 1.0, 0.0, 2147483647.0);
    if (!seed) return seed.error();
    if (*seed != std::floor(*seed)) return gr.Fail("texture_seed", "must be an integer");
    w.ground.texture_seed = static_cast<int>(*seed);
    auto albedo = gr.Number("albedo", w.ground.albedo, 0.0, 1.0);
    if (!albedo) return albedo.error();
    w.ground.albedo = *albedo;
    if (const YAML::Node t = g["texture_image"]) {
      if (!t.IsScalar() || t.as<std::string>().empty())
        return gr.Fail("texture_image", "must be an image file's path");
      w.ground.texture_image = t.as<std::string>();
    }
    auto scale = gr.Number("texture_m_per_px", w.ground.texture_m_per_px, 1e-4, 10.0);
    if (!scale) return scale.error();
    w.ground.texture_m_per_px = *scale;
  }
  if (const YAML::Node l = root["lighting"]) {
    const MapReader lr(l, "lighting");
    PALACE_RETURN_IF_ERROR(lr.CheckKeys({"level", "sun_azimuth_deg", "sun_elevation_deg"}));
    auto level = lr.Number("level", w.lighting.level, 0.0, 1.0);
    if (!level) return level.error();
    w.lighting.level = *level;
    auto az = lr.Number("sun_azimuth_deg", RadToDeg(w.lighting.sun_azimuth_rad), -360.0, 360.0);
    if (!az) return az.error();
    w.lighting.sun_azimuth_rad = DegToRad(*az);
    auto el = lr.Number("sun_elevation_deg", RadToDeg(w.lighting.sun_elevation_rad), 0.0, 90.0);
    if (!el) return el.error();
    w.lighting.sun_elevation_rad = DegToRad(*el);
  }
  PALACE_RETURN_IF_ERROR(ReadList(
      root, "lines", [](const MapReader& m) { return ParseStrip(m, false); }, &w.lines));
  PALACE_RETURN_IF_ERROR(ReadList(
      root, "curbs", [](const MapReader& m) { return ParseStrip(m, true); }, &w.curbs));
  PALACE_RETURN_IF_ERROR(ReadList(
      root, "cars",
      [](const MapReader& m) { return ParseBox(m, Eigen::Vector3d(4.5, 1.8, 1.45), 0.5); },
      &w.cars));
  PALACE_RETURN_IF_ERROR(ReadList(
      root, "boxes",
      [](const MapReader& m) { return ParseBox(m, Eigen::Vector3d(0.3, 0.3, 0.3), 0.7); },
      &w.boxes));
  PALACE_RETURN_IF_ERROR(ReadList(root, "ramps", ParseRamp, &w.ramps));
  PALACE_RETURN_IF_ERROR(ReadList(root, "low_texture", ParsePatch, &w.low_texture));
  PALACE_RETURN_IF_ERROR(ReadList(root, "viewpoints", ParseViewpoint, &w.viewpoints));
  return w;
}

void EmitVector(YAML::Emitter& out, const char* key, const Eigen::VectorXd& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i)
    out << v(i);
  out << YAML::EndSeq;
}

bool Inside(const GroundSpec& g, const Eigen::Vector2d& p) {
  return std::abs(p.x()) <= 0.5 * g.size_m.x() && std::abs(p.y()) <= 0.5 * g.size_m.y();
}

std::string FormatNumber(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// A viewpoint must be a pose the helicopter can hold above the ground; eq. 2.11's angles are
// unique only for |pitch| < 90°, and a camera pitched past vertical would look backwards.
Status ValidateViewpoint(const ViewpointSpec& v, const std::string& where) {
  auto fail = [&](const std::string& field, const std::string& what) {
    return MakeError(ErrorCode::kInvalidArgument, where + "." + field + ": " + what);
  };
  if (v.name.empty()) return fail("name", "must not be empty");
  if (!v.position_ned_m.allFinite()) return fail("position_ned_m", "must be finite");
  if (!(v.position_ned_m.z() < 0)) {
    return fail("position_ned_m",
                "D must be < 0 (above the ground), got " + FormatNumber(v.position_ned_m.z()));
  }
  // The 1e-9° tolerances: ±360° or ±90° written in degrees come back from radians a few ulps
  // beyond.
  const double roll_deg = RadToDeg(v.attitude.roll_rad);
  const double pitch_deg = RadToDeg(v.attitude.pitch_rad);
  const double yaw_deg = RadToDeg(v.attitude.yaw_rad);
  if (!(std::abs(roll_deg) < 90.0)) {
    return fail("attitude_deg", "roll must be in (-90, 90), got " + FormatNumber(roll_deg));
  }
  if (!(std::abs(pitch_deg) < 90.0)) {
    return fail("attitude_deg", "pitch must be in (-90, 90), got " + FormatNumber(pitch_deg));
  }
  if (!(std::abs(yaw_deg) <= 360.0 + 1e-9)) {
    return fail("attitude_deg", "yaw must be in [-360, 360], got " + FormatNumber(yaw_deg));
  }
  const double camera_pitch_deg = RadToDeg(v.camera_pitch_rad);
  if (!(std::abs(camera_pitch_deg) <= 90.0 + 1e-9)) {
    return fail("camera_pitch_deg", "must be in [-90, 90], got " + FormatNumber(camera_pitch_deg));
  }
  return Status::Ok();
}

Status ValidateViewpoints(const std::vector<ViewpointSpec>& viewpoints) {
  for (std::size_t i = 0; i < viewpoints.size(); ++i) {
    const std::string where = "viewpoints[" + std::to_string(i) + "]";
    PALACE_RETURN_IF_ERROR(ValidateViewpoint(viewpoints[i], where));
    for (std::size_t j = 0; j < i; ++j) {
      if (viewpoints[j].name == viewpoints[i].name) {
        return MakeError(ErrorCode::kInvalidArgument,
                         where + ".name: duplicate name '" + viewpoints[i].name +
                             "' (also viewpoints[" + std::to_string(j) + "])");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

const ViewpointSpec* FindViewpoint(const World& world, const std::string& name) {
  for (const auto& v : world.viewpoints) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

Status ValidateWorld(const World& w) {
  if (!(w.ground.size_m.minCoeff() > 0))
    return MakeError(ErrorCode::kInvalidArgument, "ground.size_m must be positive");
  if (!(w.ground.size_m.maxCoeff() <= kHuge))
    return MakeError(ErrorCode::kInvalidArgument,
                     "ground.size_m must be at most " + internal::FormatNumber(kHuge) + " m, got " +
                         internal::FormatNumber(w.ground.size_m.maxCoeff()));
  auto outside = [&](const std::string& what, std::size_t i, const Eigen::Vector2d& p) {
    return MakeError(ErrorCode::kInvalidArgument,
                     what + "[" + std::to_string(i) + "] lies outside the ground (" +
                         std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")");
  };
  for (std::size_t i = 0; i < w.lines.size(); ++i) {
    if (!Inside(w.ground, w.lines[i].from_ne_m) || !Inside(w.ground, w.lines[i].to_ne_m)) {
      return outside("lines", i, w.lines[i].from_ne_m);
    }
  }
  for (std::size_t i = 0; i < w.curbs.size(); ++i) {
    if (!Inside(w.ground, w.curbs[i].from_ne_m) || !Inside(w.ground, w.curbs[i].to_ne_m)) {
      return outside("curbs", i, w.curbs[i].from_ne_m);
    }
  }
  for (const auto& [list, name] : {std::pair{&w.cars, "cars"}, std::pair{&w.boxes, "boxes"}}) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const BoxSpec& b = (*list)[i];
      if (!Inside(w.ground, b.center_ne_m)) return outside(name, i, b.center_ne_m);
      if (!(b.size_m.minCoeff() > 0)) {
        return MakeError(ErrorCode::kInvalidArgument,
                         std::string(name) + "[" + std::to_string(i) + "].size_m must be positive");
      }
    }
  }
  for (std::size_t i = 0; i < w.ramps.size(); ++i) {
    if (!Inside(w.ground, w.ramps[i].center_ne_m))
      return outside("ramps", i, w.ramps[i].center_ne_m);
  }
  for (std::size_t i = 0; i < w.low_texture.size(); ++i) {
    if (!Inside(w.ground, w.low_texture[i].center_ne_m)) {
      return outside("low_texture", i, w.low_texture[i].center_ne_m);
    }
  }
  return ValidateViewpoints(w.viewpoints);
}

Expected<World> ParseWorld(const std::string& yaml_text, const std::string& source_name) {
  Expected<World> world = MakeError(ErrorCode::kParseError, "empty");
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) {
      return MakeError(ErrorCode::kParseError, source_name + ": the document is not a map");
    }
    world = ParseRoot(root);
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kParseError, source_name + ": " + e.what());
  }
  if (!world) return world.error().WithContext(source_name);
  // The photograph's path, from the world file's folder; checked here, where the file is named.
  if (std::string& image = world->ground.texture_image; !image.empty()) {
    auto resolved =
        ResolveGroundImagePath(image, std::filesystem::path(source_name).parent_path().string());
    if (!resolved) return resolved.error().WithContext(source_name + ": ground.texture_image");
    image = *resolved;
  }
  if (Status s = ValidateWorld(*world); !s) return s.error().WithContext(source_name);
  return world;
}

Expected<World> ReadWorld(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return MakeError(ErrorCode::kIoError, "cannot open " + path + ": " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseWorld(text.str(), path);
}

Expected<std::string> ResolveGroundImagePath(const std::string& path, const std::string& base_dir) {
  std::filesystem::path p(path);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  std::error_code ec;
  p = std::filesystem::absolute(p, ec).lexically_normal();
  if (ec || !std::filesystem::is_regular_file(p, ec))
    return MakeError(ErrorCode::kNotFound, p.string() + ": no such image file");
  return p.string();
}

std::string ToYaml(const World& w) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << w.name;
  out << YAML::Key << "ground" << YAML::Value << YAML::BeginMap;
  EmitVector(out, "size_m", w.ground.size_m);
  out << YAML::Key << "texture_seed" << YAML::Value << w.ground.texture_seed;
  if (!w.ground.texture_image.empty()) {
    out << YAML::Key << "texture_image" << YAML::Value << w.ground.texture_image;
    out << YAML::Key << "texture_m_per_px" << YAML::Value << w.ground.texture_m_per_px;
  }
  out << YAML::Key << "albedo" << YAML::Value << w.ground.albedo << YAML::EndMap;
  out << YAML::Key << "lighting" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "level" << YAML::Value << w.lighting.level;
  out << YAML::Key << "sun_azimuth_deg" << YAML::Value << RadToDeg(w.lighting.sun_azimuth_rad);
  out << YAML::Key << "sun_elevation_deg" << YAML::Value << RadToDeg(w.lighting.sun_elevation_rad)
      << YAML::EndMap;
  for (const auto& [list, key] : {std::pair{&w.lines, "lines"}, std::pair{&w.curbs, "curbs"}}) {
    out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (const auto& s : *list) {
      out << YAML::Flow << YAML::BeginMap;
      EmitVector(out, "from_ne_m", s.from_ne_m);
      EmitVector(out, "to_ne_m", s.to_ne_m);
      out << YAML::Key << "width_m" << YAML::Value << s.width_m;
      if (list == &w.curbs) out << YAML::Key << "height_m" << YAML::Value << s.height_m;
      out << YAML::Key << "albedo" << YAML::Value << s.albedo << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  for (const auto& [list, key] : {std::pair{&w.cars, "cars"}, std::pair{&w.boxes, "boxes"}}) {
    out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (const auto& b : *list) {
      out << YAML::Flow << YAML::BeginMap;
      EmitVector(out, "center_ne_m", b.center_ne_m);
      out << YAML::Key << "heading_deg" << YAML::Value << RadToDeg(b.heading_rad);
      EmitVector(out, "size_m", b.size_m);
      out << YAML::Key << "albedo" << YAML::Value << b.albedo << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "ramps" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : w.ramps) {
    out << YAML::Flow << YAML::BeginMap;
    EmitVector(out, "center_ne_m", r.center_ne_m);
    out << YAML::Key << "heading_deg" << YAML::Value << RadToDeg(r.heading_rad);
    EmitVector(out, "size_m", r.size_m);
    out << YAML::Key << "slope_deg" << YAML::Value << RadToDeg(r.slope_rad);
    out << YAML::Key << "albedo" << YAML::Value << r.albedo << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "low_texture" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : w.low_texture) {
    out << YAML::Flow << YAML::BeginMap;
    EmitVector(out, "center_ne_m", p.center_ne_m);
    out << YAML::Key << "heading_deg" << YAML::Value << RadToDeg(p.heading_rad);
    EmitVector(out, "size_m", p.size_m);
    out << YAML::Key << "albedo" << YAML::Value << p.albedo << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "viewpoints" << YAML::Value << YAML::BeginSeq;
  for (const auto& v : w.viewpoints) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << v.name;
    EmitVector(out, "position_ned_m", v.position_ned_m);
    EmitVector(out, "attitude_deg",
               Eigen::Vector3d(RadToDeg(v.attitude.roll_rad), RadToDeg(v.attitude.pitch_rad),
                               RadToDeg(v.attitude.yaw_rad)));
    out << YAML::Key << "camera_pitch_deg" << YAML::Value << RadToDeg(v.camera_pitch_rad)
        << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace palace::sim
