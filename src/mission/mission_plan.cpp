#include "palace/mission/mission_plan.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "palace/core/frames.hpp"

namespace palace::mission {
namespace {

// "<name>:<line>: <field>: <what>"
Error PlanError(const std::string& name, const YAML::Node& node, const std::string& field,
                const std::string& what) {
  const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
  return Error{ErrorCode::kParseError,
               name + (line > 0 ? ":" + std::to_string(line) : "") + ": " + field + ": " + what};
}

// A map key as text. YAML allows any node as a key ("[0, 0]: 1"), on which as<std::string>()
// throws: such a key is named by its kind, and is then an unknown field like any other.
std::string KeyName(const YAML::Node& key) {
  if (key.IsScalar()) return key.Scalar();
  return key.IsSequence() ? "[a list]" : key.IsMap() ? "{a map}" : "(an empty key)";
}

Expected<double> Number(const std::string& name, const YAML::Node& map, const std::string& key,
                        const std::string& field, double fallback, double lo, double hi) {
  const YAML::Node node = map[key];
  if (!node.IsDefined()) return fallback;
  double v = 0;
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a number");
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    return PlanError(name, node, field, "must be a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi)
    return PlanError(name, node, field,
                     "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

Expected<Eigen::Vector2d> NorthEast(const std::string& name, const YAML::Node& map,
                                    const std::string& field) {
  const YAML::Node node = map["ne_m"];
  if (!node.IsDefined()) return PlanError(name, map, field + ".ne_m", "missing");
  if (!node.IsSequence() || node.size() != 2)
    return PlanError(name, node, field + ".ne_m", "must be [north, east] in metres");
  Eigen::Vector2d ne;
  for (int i = 0; i < 2; ++i) {
    try {
      ne[i] = node[static_cast<std::size_t>(i)].as<double>();
    } catch (const YAML::Exception&) {
      return PlanError(name, node, field + ".ne_m", "must be [north, east] in metres");
    }
    if (!(std::abs(ne[i]) <= 10'000))
      return PlanError(name, node, field + ".ne_m", "must be finite and within 10 km");
  }
  return ne;
}

Expected<MissionWaypoint> ParseWaypoint(const std::string& name, const YAML::Node& node,
                                        int index) {
  const std::string field = "waypoints[" + std::to_string(index) + "]";
  if (!node.IsMap()) return PlanError(name, node, field, "must be a map");
  MissionWaypoint wp;
  wp.id = index + 1;
  auto ne = NorthEast(name, node, field);
  if (!ne) return ne.error();
  auto height = Number(name, node, "height_m", field + ".height_m", -1, 1, 500);
  if (!height) return height.error();
  if (*height < 0) return PlanError(name, node, field + ".height_m", "missing");
  wp.p_inertial_m = Eigen::Vector3d(ne->x(), ne->y(), -*height);
  auto yaw = Number(name, node, "yaw_deg", field + ".yaw_deg", std::nan(""), -360, 360);
  if (!node["yaw_deg"].IsDefined()) {
    wp.yaw_rad = std::nan("");
  } else if (!yaw) {
    return yaw.error();
  } else {
    wp.yaw_rad = DegToRad(*yaw);
  }
  auto hover = Number(name, node, "hover_s", field + ".hover_s", 0, 0, 3600);
  if (!hover) return hover.error();
  wp.hover_s = *hover;
  auto speed = Number(name, node, "speed_mps", field + ".speed_mps", 0, 0, 20);
  if (!speed) return speed.error();
  wp.speed_mps = *speed;
  if (const YAML::Node land = node["land"]; land.IsDefined()) {
    try {
      wp.land = land.as<bool>();
    } catch (const YAML::Exception&) {
      return PlanError(name, land, field + ".land", "must be true or false");
    }
  }
  for (const auto& kv : node) {
    const std::string key = KeyName(kv.first);
    if (key != "ne_m" && key != "height_m" && key != "yaw_deg" && key != "hover_s" &&
        key != "speed_mps" && key != "land")
      return PlanError(name, kv.first, field + "." + key, "unknown field");
  }
  return wp;
}

Status ParseLanding(const std::string& name, const YAML::Node& node, LandingSettings* s) {
  if (!node.IsDefined()) return Status::Ok();
  if (!node.IsMap()) return PlanError(name, node, "landing", "must be a map");
  struct Field {
    const char* key;
    double* value;
    double lo, hi;
  };
  const Field fields[] = {{"survey_height_m", &s->survey_height_m, 3, 100},
                          {"search_radius_m", &s->search_radius_m, 0, 1000},
                          {"glide_step_m", &s->glide_step_m, 1, 30},
                          {"final_glide_height_m", &s->final_glide_height_m, 1, 30},
                          {"constant_estimate_below_m", &s->constant_estimate_below_m, 0.5, 30},
                          {"overlap", &s->overlap, 0, 0.9},
                          {"high_review_m", &s->high_review_m, 10, 1000},
                          {"descend_to_m", &s->descend_to_m, 3, 1000},
                          {"spiral_radius_m", &s->spiral_radius_m, 2, 200},
                          {"spiral_drop_per_turn_m", &s->spiral_drop_per_turn_m, 2, 200},
                          {"reverify_min_height_m", &s->reverify_min_height_m, 1, 100},
                          {"reverify_min_clearance_m", &s->reverify_min_clearance_m, 0, 50}};
  for (const auto& kv : node) {
    const std::string key = KeyName(kv.first);
    bool known = false;
    if (key == "reverify_glide_steps") {
      known = true;
      try {
        s->reverify_glide_steps = kv.second.as<bool>();
      } catch (const YAML::Exception&) {
        return PlanError(name, kv.second, "landing." + key, "must be true or false");
      }
    }
    for (const Field& f : fields) {
      if (key != f.key) continue;
      known = true;
      auto v = Number(name, node, key, "landing." + key, *f.value, f.lo, f.hi);
      if (!v) return v.error();
      *f.value = *v;
    }
    if (!known) return PlanError(name, kv.first, "landing." + key, "unknown field");
  }
  return s->Validate();
}

}  // namespace

const char* AutonomyLevelName(AutonomyLevel level) {
  switch (level) {
    case AutonomyLevel::kFull:
      return "full";
    case AutonomyLevel::kApproveSite:
      return "approve_site";
    case AutonomyLevel::kApproveAll:
      return "approve_all";
  }
  return "?";
}

Status LandingSettings::Validate() const {
  if (!(survey_height_m >= min_survey_height_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "landing: survey height must be at least the minimum survey height (" +
                         std::to_string(min_survey_height_m) + " m)");
  if (!(final_glide_height_m > 0 && final_glide_height_m < survey_height_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "landing: the final glide height must be below the survey height");
  if (!(descend_to_m >= survey_height_m && descend_to_m < high_review_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "landing: the spiral descent's end height (descend_to_m) must be at least "
                     "the survey height and below high_review_m");
  if (!(constant_estimate_below_m > 0 && constant_estimate_below_m <= final_glide_height_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "landing: the constant-estimate height must be at most the final glide "
                     "height (the fixes stop in the final descent, not before it)");
  return Status::Ok();
}

Eigen::Vector2d MissionPlan::nominal_landing_ne_m() const {
  if (waypoints.empty()) return Eigen::Vector2d::Zero();
  return waypoints.back().p_inertial_m.head<2>();
}

Status MissionPlan::Validate() const {
  if (waypoints.empty()) return MakeError(ErrorCode::kInvalidArgument, "mission: no waypoints");
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i)
    if (waypoints[i].land)
      return MakeError(ErrorCode::kInvalidArgument, "mission: waypoints[" + std::to_string(i) +
                                                        "] lands, but only the last waypoint may");
  if (!waypoints.back().land)
    return MakeError(ErrorCode::kInvalidArgument,
                     "mission: the last waypoint must have land: true (the nominal landing point)");
  if (!(approval_timeout_s >= 0))
    return MakeError(ErrorCode::kInvalidArgument, "mission: approval timeout must be >= 0 s");
  return landing.Validate();
}

Expected<MissionPlan> ParseMissionPlan(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return Error{ErrorCode::kParseError,
                 name + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg};
  }
  if (!root.IsMap()) return PlanError(name, root, "mission", "must be a YAML map");
  MissionPlan plan;
  const YAML::Node waypoints = root["waypoints"];
  if (!waypoints.IsDefined()) return PlanError(name, root, "waypoints", "missing");
  if (!waypoints.IsSequence() || waypoints.size() == 0 || waypoints.size() > 1000)
    return PlanError(name, waypoints, "waypoints", "must be a list of 1..1000 waypoints");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    auto wp = ParseWaypoint(name, waypoints[i], static_cast<int>(i));
    if (!wp) return wp.error();
    plan.waypoints.push_back(*wp);
  }
  if (const YAML::Node rally = root["rally"]; rally.IsDefined()) {
    if (!rally.IsMap()) return PlanError(name, rally, "rally", "must be a map");
    auto ne = NorthEast(name, rally, "rally");
    if (!ne) return ne.error();
    auto height = Number(name, rally, "height_m", "rally.height_m", 20, 1, 500);
    if (!height) return height.error();
    plan.rally_p_inertial_m = Eigen::Vector3d(ne->x(), ne->y(), -*height);
  } else {
    plan.rally_p_inertial_m = plan.waypoints.front().p_inertial_m;
  }
  if (const YAML::Node a = root["autonomy"]; a.IsDefined()) {
    const std::string level = a.IsScalar() ? a.as<std::string>() : "";
    if (level == "full")
      plan.autonomy = AutonomyLevel::kFull;
    else if (level == "approve_site")
      plan.autonomy = AutonomyLevel::kApproveSite;
    else if (level == "approve_all")
      plan.autonomy = AutonomyLevel::kApproveAll;
    else
      return PlanError(name, a, "autonomy", "must be full, approve_site or approve_all");
  }
  auto timeout = Number(name, root, "approval_timeout_s", "approval_timeout_s", 30, 0, 3600);
  if (!timeout) return timeout.error();
  plan.approval_timeout_s = *timeout;
  PALACE_RETURN_IF_ERROR(ParseLanding(name, root["landing"], &plan.landing));
  for (const auto& kv : root) {
    const std::string key = KeyName(kv.first);
    if (key != "waypoints" && key != "rally" && key != "autonomy" && key != "approval_timeout_s" &&
        key != "landing")
      return PlanError(name, kv.first, key, "unknown field");
  }
  if (Status st = plan.Validate(); !st) return st.error().WithContext(name);
  return plan;
}

Status ParseLandingSettings(const std::string& text, const std::string& name,
                            LandingSettings* settings) {
  const std::size_t first = text.find_first_not_of(" \t");
  const bool braced = first != std::string::npos && text[first] == '{';
  YAML::Node node;
  try {
    node = YAML::Load(braced ? text : "{" + text + "}");
  } catch (const YAML::Exception& e) {
    return Error{ErrorCode::kParseError, name + ": not a YAML map of landing fields: " + e.msg};
  }
  LandingSettings s = *settings;
  if (Status st = ParseLanding(name, node, &s); !st) {
    const std::string& m = st.error().message;
    return m.rfind(name, 0) == 0 ? st : st.error().WithContext(name);
  }
  *settings = s;
  return Status::Ok();
}

Expected<MissionPlan> ReadMissionPlan(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, path + ": cannot read the mission file");
  std::stringstream text;
  text << in.rdbuf();
  if (text.str().size() > (1 << 20))
    return MakeError(ErrorCode::kInvalidArgument, path + ": larger than 1 MB: not a mission file");
  return ParseMissionPlan(text.str(), path);
}

}  // namespace palace::mission
