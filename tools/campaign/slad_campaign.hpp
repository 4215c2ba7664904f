// The SLAD Monte Carlo campaign (thesis §4.1.3) on rendered parking lots: per trial a fresh
// lot and a jittered viewpoint, one stereo frame, the stereo pipeline, SLAD, and the verdict
// against the renderer's truth (palace::eval judges; docs/campaign.md defines the outcomes).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "experiments.hpp"
#include "palace/core/expected.hpp"
#include "palace/sim/gl_context.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/slad/slad.hpp"
#include "palace/stereo/stereo_pipeline.hpp"
#include "trial_pictures.hpp"
#include "trial_record.hpp"

namespace palace::campaign {

struct SladCampaignOptions {
  int trials = 1;  // per condition
  std::uint32_t seed = 1;
  std::vector<std::string> experiments;  // canonical order
  Shard shard;
  int pyramid_level = 0;
  int threads = 1;              // stereo matcher row bands
  double noise_sigma_dn = 1.0;  // camera read noise
  int supersample = 2;          // render samples per pixel a side
  // Stereo frames per trial, hovering at the trial's pose (each with its own sensor noise),
  // their range maps averaged (stereo::AverageRanges) before SLAD, whose noise model counts them.
  int frames = 1;
  int stereo_paths = 5;          // semi-global matching paths: 5, or 3 without the diagonals
  double truth_cell_m = 0.05;    // truth grid cell
  int truth_stride = 4;          // every n-th truth cell is tried as a visible safe site
  bool fixed_roughness = false;  // R_limit = R_max (the thesis) instead of SLAD's dynamic limit
  // SLAD's noise model at its calibration (0.1 px) only, not raised to the stereo's per-frame
  // estimate of the disparity error (stereo::RefineStats) where that is larger.
  bool calibrated_noise = false;
  // TrialRecord::noise_model's name of that choice: "calibrated" or "measured".
  const char* NoiseModelName() const { return calibrated_noise ? "calibrated" : "measured"; }
  // The cameras' auto-exposure (sim::AutoExposure, the flight simulator's controller) settled at
  // the trial's pose before its frames; false: the nominal exposure, as the thesis's RIPTIDE
  // images were rendered (dim lots dark).
  bool auto_exposure = true;
  const char* ExposureName() const { return auto_exposure ? "auto" : "fixed"; }
  // A photograph for every lot's ground (sim::GroundSpec::texture_image); empty: procedural.
  std::string ground_texture;
  double ground_texture_m_per_px = 0.02;
  sim::GlBackend backend = sim::GlBackend::kAuto;
  // When set, trials leave their pictures in pictures_dir/<condition>_<trial>/
  // (trial_pictures.hpp): the false positives and negatives, or all with pictures_of_all
  // (an error outcome returns before: it has none).
  std::string pictures_dir;
  bool pictures_of_all = false;
  // When not empty, only these (condition id, trial) pairs are run (to look at a few again).
  std::set<std::pair<std::string, int>> only;
};

// Viewpoint turbulence of a trial (thesis §4.1.3's varied viewpoints).
struct Jitter {
  static constexpr double kHorizontalM = 1.5;
  static constexpr double kYawDeg = 10.0;
  static constexpr double kRollPitchDeg = 3.0;
  static constexpr double kHeightFraction = 0.03;
};

// One (condition, trial) of the ordered campaign; global_index k decides the shard.
struct TrialTask {
  Condition condition;
  int trial = 0;
  long global_index = 0;
};
// Every (condition, trial) of the options' experiments, in order, then those of its shard.
std::vector<TrialTask> AllTasks(const SladCampaignOptions& options);
std::vector<TrialTask> ShardTasks(const SladCampaignOptions& options);

class SladCampaign {
 public:
  // The rig and the stereo pipeline (once per campaign: the models do not change).
  static Expected<std::unique_ptr<SladCampaign>> Create(const SladCampaignOptions& options);

  // Runs one trial. Problems of the trial (a pose underground, a failed render) are recorded
  // as outcome "error"; an error returned means the campaign cannot go on (no GL).
  Expected<TrialRecord> Run(const TrialTask& task);

  const SladCampaignOptions& options() const { return m_options; }
  const sim::StereoRig& rig() const { return m_rig; }

 private:
  SladCampaign() = default;
  Expected<slad::Slad*> SladFor(int grid_cells);
  // Run's stages; each error names its stage ("render: ...").
  // The trial's frames rendered and ranged into m_frame, m_stereo and m_range (their average);
  // *measured_sigma: the stereo's mean disparity-error estimate (NaN if a frame has none).
  // The exposure a hovering camera's auto-exposure settles at over the trial's pose (metering
  // frames into m_frame), set on the renderer; rec->exposure_gain.
  Status SettleExposure(sim::StereoRenderer* renderer, const sim::VehiclePose& pose,
                        TrialRecord* rec);
  Status RangeFrames(sim::StereoRenderer* renderer, const sim::VehiclePose& pose,
                     std::chrono::steady_clock::time_point render_start, TrialRecord* rec,
                     double* measured_sigma);
  // SLAD on m_range (a grid size's first run untimed).
  Expected<slad::SladSite> FindSite(slad::Slad* slad, int grid_cells,
                                    const camera::CahvorModel& rect_left,
                                    const slad::ViewGeometry& view, double measured_sigma,
                                    TrialRecord* rec);
  // The truth over what the left camera sees, and the verdict on the site.
  Status JudgeAgainstTruth(const sim::World& world, const sim::StereoRenderer& renderer,
                           const slad::SladSite& site, TrialRecord* rec,
                           sim::ImageLandingTruth* image);
  // m_rectified_left, the image SLAD's pixel refers to, for the trial's pictures.
  Status RectifyLeftForPictures();
  TrialPictures PicturesOf(const TrialRecord& rec, const cv::Mat& truth_safe_u8,
                           const slad::Slad* slad, const slad::SladSite* site,
                           const camera::CahvorModel& rect_left) const;
  SladCampaignOptions m_options;
  sim::StereoRig m_rig;
  std::optional<stereo::StereoPipeline> m_pipeline;
  std::map<int, slad::Slad> m_slad;  // one per grid size: its maps are reused
  std::set<int> m_warm;              // grid sizes run once already
  sim::StereoFrame m_frame;          // images reused across trials
  stereo::StereoResult m_stereo;
  std::vector<cv::Mat> m_frame_ranges;  // one per frame (frames > 1)
  cv::Mat m_range;                      // SLAD's input: the frames' average
  cv::Mat m_reduced, m_rectified_left;  // for failure pictures
  stereo::PyramidBuffers m_reduce_buffers;
};

}  // namespace palace::campaign
