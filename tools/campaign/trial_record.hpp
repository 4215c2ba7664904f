// One trial of a campaign as a line of trials.jsonl, and back.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "palace/core/expected.hpp"
#include "palace/eval/outcome.hpp"

namespace palace::campaign {

// The outcome of a trial, judged against the renderer's truth (palace::eval, docs/campaign.md).
using eval::Outcome;
using eval::OutcomeName;
using eval::ParseOutcome;

struct TrialRecord {
  // Which trial.
  std::string condition, experiment;
  double value = 0;
  int trial = 0;
  std::uint32_t seed = 0;  // this trial's seed (scene, viewpoint and sensor noise)
  // The campaign it belongs to (merge refuses to mix campaigns).
  std::uint32_t campaign_seed = 1;
  int trials_per_condition = 1;
  int pyramid_level = 0;
  int frames = 1;  // stereo frames averaged per trial (hovering)
  int paths = 5;   // semi-global matching paths of the stereo (5 or 3)
  // SLAD's stereo noise model: "measured" (raised to the stereo's per-frame estimate where
  // larger) or "calibrated" (0.1 px always; every record from before the estimate existed).
  std::string noise_model = "measured";
  // The cameras' exposure: "auto" (settled by the auto-exposure at the pose) or "fixed" (nominal;
  // every record from before auto-exposure), and the gain it settled at.
  std::string exposure = "auto";
  double exposure_gain = 1;
  // The lots' ground texture: the photograph's file name, or "" for the procedural texture.
  std::string ground_texture;
  // The sources the campaign was built from ("palace 0.1.0+<git describe>", build_info.hpp;
  // empty in records written before it was recorded).
  std::string palace_build;
  // What SLAD said.
  bool found = false;
  Outcome outcome = Outcome::kError;
  std::optional<Eigen::Vector2d> pixel;     // left rectified image at the pyramid level
  std::optional<Eigen::Vector2d> world_ne;  // the site, inertial north-east metres
  std::optional<double> site_down_m;        // its down (0 on the ground): a sanity check
  double confidence = 0;
  std::string reason;    // SLAD's "no safe site" reason
  bool descend = false;  // SLAD's "no safe site" was "descend": the ground too far to judge
  // SladSite's; NaN (null in JSON) when nothing was judged, as in a trial that failed before SLAD.
  double roughness_limit_m = std::numeric_limits<double>::quiet_NaN();
  double disparity_sigma_px = 0;                      // the noise model's σ_d in force
  std::optional<double> measured_disparity_sigma_px;  // the stereo's estimate (frames' mean)
  double slad_ms = 0, stereo_ms = 0, render_ms = 0, truth_ms = 0;
  double stereo_density = 0;  // valid fraction of the disparity image
  // The truth.
  bool truth_safe_visible = false;         // a safe site whose whole footprint the left camera sees
  std::optional<double> site_clearance_m;  // truth distance to hazard at the site's cell
  // Truth distance to hazard of the roomiest safe site in full view (none: no such site); a
  // value just over base / 2 is a site safe by centimetres.
  std::optional<double> truth_visible_clearance_m;
  int truth_safe_cells = 0;  // safe cells of the truth grid
  // How far the truth is from SLAD's decision boundary: with a safe site in full view, its
  // clearance beyond base / 2; without, how far the roomiest ground of the truth grid falls
  // short of base / 2 (0 when a safe site is there but not in full view). Issue 24's
  // "resolvable" trials have ≥ 0.3 m of it from ≤ 20 m (campaign_summary.hpp).
  std::optional<double> truth_margin_m;
  std::string error;  // outcome "error": the message
  // How the trial was set up (to reproduce it).
  std::uint32_t lot_seed = 0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_deg = Eigen::Vector3d::Zero();  // roll, pitch, yaw
};

nlohmann::json ToJson(const TrialRecord& record);
// Errors name the missing or malformed key.
Expected<TrialRecord> TrialFromJson(const nlohmann::json& j);

}  // namespace palace::campaign
