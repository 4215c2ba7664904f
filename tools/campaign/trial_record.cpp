#include "trial_record.hpp"

#include <cmath>
#include <limits>

namespace palace::campaign {

using json = nlohmann::json;

namespace {

json Pair(const std::optional<Eigen::Vector2d>& v) {
  return v ? json::array({v->x(), v->y()}) : json(nullptr);
}

json Triple(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

Expected<const json*> Key(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end())
    return MakeError(ErrorCode::kInvalidArgument, std::string("no key '") + key + "'");
  return &*it;
}

}  // namespace

json ToJson(const TrialRecord& r) {
  json j = {{"condition", r.condition},
            {"experiment", r.experiment},
            {"value", r.value},
            {"trial", r.trial},
            {"seed", r.seed},
            {"found", r.found},
            {"outcome", OutcomeName(r.outcome)},
            {"pixel", Pair(r.pixel)},
            {"world_ne", Pair(r.world_ne)},
            {"site_down_m", r.site_down_m ? json(*r.site_down_m) : json(nullptr)},
            {"confidence", r.confidence},
            {"reason", r.reason},
            {"descend", r.descend},
            {"roughness_limit_m",
             std::isfinite(r.roughness_limit_m) ? json(r.roughness_limit_m) : json(nullptr)},
            {"disparity_sigma_px", r.disparity_sigma_px},
            {"measured_disparity_sigma_px",
             r.measured_disparity_sigma_px ? json(*r.measured_disparity_sigma_px) : json(nullptr)},
            {"slad_ms", r.slad_ms},
            {"stereo_ms", r.stereo_ms},
            {"stereo_density", r.stereo_density},
            {"truth_safe_visible", r.truth_safe_visible},
            {"site_clearance_m", r.site_clearance_m ? json(*r.site_clearance_m) : json(nullptr)},
            {"truth_visible_clearance_m",
             r.truth_visible_clearance_m ? json(*r.truth_visible_clearance_m) : json(nullptr)},
            {"truth_safe_cells", r.truth_safe_cells},
            {"truth_margin_m", r.truth_margin_m ? json(*r.truth_margin_m) : json(nullptr)},
            {"render_ms", r.render_ms},
            {"truth_ms", r.truth_ms},
            {"lot_seed", r.lot_seed},
            {"position_ned_m", Triple(r.position_ned_m)},
            {"attitude_deg", Triple(r.attitude_deg)},
            {"campaign_seed", r.campaign_seed},
            {"trials_per_condition", r.trials_per_condition},
            {"pyramid_level", r.pyramid_level},
            {"frames", r.frames},
            {"paths", r.paths},
            {"noise_model", r.noise_model},
            {"ground_texture", r.ground_texture},
            {"exposure", r.exposure},
            {"exposure_gain", r.exposure_gain},
            {"palace_build", r.palace_build}};
  if (r.outcome == Outcome::kError) j["error"] = r.error;
  return j;
}

Expected<TrialRecord> TrialFromJson(const json& j) {
  if (!j.is_object()) return MakeError(ErrorCode::kInvalidArgument, "not a JSON object");
  TrialRecord r;
  try {
    for (const char* key : {"condition", "experiment", "value", "trial", "seed", "outcome",
                            "campaign_seed", "trials_per_condition", "pyramid_level"}) {
      auto k = Key(j, key);
      if (!k) return k.error();
    }
    r.condition = j.at("condition").get<std::string>();
    r.experiment = j.at("experiment").get<std::string>();
    r.value = j.at("value").get<double>();
    r.trial = j.at("trial").get<int>();
    r.seed = j.at("seed").get<std::uint32_t>();
    auto outcome = ParseOutcome(j.at("outcome").get<std::string>());
    if (!outcome) return outcome.error();
    r.outcome = *outcome;
    r.campaign_seed = j.at("campaign_seed").get<std::uint32_t>();
    r.trials_per_condition = j.at("trials_per_condition").get<int>();
    r.pyramid_level = j.at("pyramid_level").get<int>();
    r.frames = j.value("frames", 1);  // records from before --frames averaged one
    r.paths = j.value("paths", 5);    // records from before --paths used five
    r.noise_model = j.value("noise_model", std::string("calibrated"));  // before the estimate
    r.palace_build = j.value("palace_build", std::string());
    r.ground_texture = j.value("ground_texture", std::string());  // before photographs: none
    r.exposure = j.value("exposure", std::string("fixed"));       // before auto-exposure
    r.exposure_gain = j.value("exposure_gain", 1.0);
    r.descend = j.value("descend", false);
    r.found = j.value("found", false);
    const auto pair = [&j](const char* key) -> std::optional<Eigen::Vector2d> {
      const auto it = j.find(key);
      if (it == j.end() || !it->is_array() || it->size() != 2) return std::nullopt;
      return Eigen::Vector2d((*it)[0].get<double>(), (*it)[1].get<double>());
    };
    const auto triple = [&j](const char* key) -> Eigen::Vector3d {
      const auto it = j.find(key);
      if (it == j.end() || !it->is_array() || it->size() != 3) return Eigen::Vector3d::Zero();
      return {(*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>()};
    };
    r.pixel = pair("pixel");
    r.world_ne = pair("world_ne");
    r.confidence = j.value("confidence", 0.0);
    r.reason = j.value("reason", std::string());
    // null: nothing was judged (no range data, or all of it too noisy).
    r.roughness_limit_m = j.contains("roughness_limit_m") && j["roughness_limit_m"].is_number()
                              ? j["roughness_limit_m"].get<double>()
                              : std::numeric_limits<double>::quiet_NaN();
    r.disparity_sigma_px = j.value("disparity_sigma_px", 0.0);
    if (j.contains("measured_disparity_sigma_px") && j["measured_disparity_sigma_px"].is_number())
      r.measured_disparity_sigma_px = j["measured_disparity_sigma_px"].get<double>();
    r.slad_ms = j.value("slad_ms", 0.0);
    r.stereo_ms = j.value("stereo_ms", 0.0);
    r.render_ms = j.value("render_ms", 0.0);
    r.stereo_density = j.value("stereo_density", 0.0);
    r.truth_ms = j.value("truth_ms", 0.0);
    r.truth_safe_visible = j.value("truth_safe_visible", false);
    if (j.contains("site_clearance_m") && j["site_clearance_m"].is_number())
      r.site_clearance_m = j["site_clearance_m"].get<double>();
    if (j.contains("truth_visible_clearance_m") && j["truth_visible_clearance_m"].is_number())
      r.truth_visible_clearance_m = j["truth_visible_clearance_m"].get<double>();
    r.truth_safe_cells = j.value("truth_safe_cells", 0);
    if (j.contains("truth_margin_m") && j["truth_margin_m"].is_number())
      r.truth_margin_m = j["truth_margin_m"].get<double>();
    if (j.contains("site_down_m") && j["site_down_m"].is_number())
      r.site_down_m = j["site_down_m"].get<double>();
    r.error = j.value("error", std::string());
    r.lot_seed = j.value("lot_seed", std::uint32_t{0});
    r.position_ned_m = triple("position_ned_m");
    r.attitude_deg = triple("attitude_deg");
  } catch (const json::exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, std::string("malformed trial: ") + e.what());
  }
  return r;
}

}  // namespace palace::campaign
