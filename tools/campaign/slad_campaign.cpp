#include "slad_campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "build_info.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/eval/trial_verdict.hpp"
#include "palace/eval/truth_grid.hpp"
#include "palace/eval/visibility.hpp"
#include "palace/eval/visible_safe_site.hpp"
#include "palace/sim/auto_exposure.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/lot_generator.hpp"
#include "palace/stereo/pyramid.hpp"
#include "palace/stereo/rectification.hpp"
#include "trial_pictures.hpp"

namespace palace::campaign {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSunOnlyLevel = 0.25;  // renderer light level at 0 % ambient
// The truth grid's largest side (the grid covering the view is clipped to it).
constexpr double kMaxTruthGridM = 200.0;

// The viewpoint of a trial: §4.1.3's nominal view of the lot's centre (LookingNorthAt) turned
// about the target by a random yaw, moved horizontally, raised or lowered by a few per cent,
// and rolled and pitched a little (turbulence).
sim::VehiclePose TrialPose(const Condition& c, const Eigen::Vector2d& target_ne, SplitMix* rng) {
  const double yaw = DegToRad(rng->Uniform(-Jitter::kYawDeg, Jitter::kYawDeg));
  const double roll = DegToRad(rng->Uniform(-Jitter::kRollPitchDeg, Jitter::kRollPitchDeg));
  const double pitch = DegToRad(rng->Uniform(-Jitter::kRollPitchDeg, Jitter::kRollPitchDeg));
  const double height =
      c.height_m * (1.0 + rng->Uniform(-Jitter::kHeightFraction, Jitter::kHeightFraction));
  const double dn = rng->Uniform(-Jitter::kHorizontalM, Jitter::kHorizontalM);
  const double de = rng->Uniform(-Jitter::kHorizontalM, Jitter::kHorizontalM);
  const sim::ViewpointSpec v =
      sim::LookingNorthAt("trial", target_ne, height, DegToRad(Nominal::kCameraPitchDeg));
  // The body's offset from the target, turned by the yaw about the target.
  const Eigen::Vector2d back = v.position_ned_m.head<2>() - target_ne;
  const Eigen::Vector2d turned(std::cos(yaw) * back.x() - std::sin(yaw) * back.y(),
                               std::sin(yaw) * back.x() + std::cos(yaw) * back.y());
  sim::VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(target_ne.x() + turned.x() + dn,
                                      target_ne.y() + turned.y() + de, v.position_ned_m.z());
  pose.attitude = {roll, pitch, v.attitude.yaw_rad + yaw};
  return pose;
}

// The parking lot of a trial.
sim::LotOptions TrialLotOptions(const Condition& c, std::uint32_t lot_seed,
                                const SladCampaignOptions& options) {
  sim::LotOptions lot_options;
  lot_options.ground_texture_image = options.ground_texture;
  lot_options.ground_texture_m_per_px = options.ground_texture_m_per_px;
  lot_options.seed = lot_seed;
  lot_options.safe_areas = c.safe_areas;
  lot_options.lander_base_m = Nominal::kBaseM;
  lot_options.obstacle_spacing_m = c.spacing_m;
  // The thesis's lighting slider set RIPTIDE's ambient light; at 0 % its images kept their
  // texture, only darker (§4.1.3, Fig. 4.21): the sun still lit the lot. The renderer's level
  // scales all light, so 0 % maps to the sun alone, taken as a quarter of full light.
  lot_options.lighting_level = kSunOnlyLevel + (1.0 - kSunOnlyLevel) * c.lighting;
  return lot_options;
}

}  // namespace

std::vector<TrialTask> AllTasks(const SladCampaignOptions& options) {
  std::vector<TrialTask> tasks;
  long k = 0;
  for (const Condition& c : ConditionsOf(options.experiments))
    for (int t = 0; t < options.trials; ++t)
      tasks.push_back({c, t, k++});
  return tasks;
}

std::vector<TrialTask> ShardTasks(const SladCampaignOptions& options) {
  std::vector<TrialTask> tasks;
  for (TrialTask& t : AllTasks(options))
    if (options.shard.Runs(t.global_index) &&
        (options.only.empty() || options.only.count({t.condition.id, t.trial})))
      tasks.push_back(std::move(t));
  return tasks;
}

Expected<std::unique_ptr<SladCampaign>> SladCampaign::Create(const SladCampaignOptions& options) {
  std::unique_ptr<SladCampaign> c(new SladCampaign());
  c->m_options = options;
  c->m_rig = sim::DefaultStereoRig();
  c->m_rig.camera_pitch_rad = DegToRad(Nominal::kCameraPitchDeg);
  stereo::StereoOptions so;
  so.pyramid_level = options.pyramid_level;
  // 96 disparities at full resolution reach down to 5.4 m; halved with each pyramid level.
  so.match.max_disparity = std::max(32, (96 >> options.pyramid_level) / 16 * 16);
  so.match.threads = options.threads;
  so.match.paths = options.stereo_paths;
  so.refine.threads = options.threads;
  so.prefilter.threads = options.threads;
  // The pipeline wants the rig-frame models (the rig's own), not the posed ones.
  auto pipeline = stereo::StereoPipeline::Create(c->m_rig.left, c->m_rig.right, so);
  if (!pipeline) return pipeline.error().WithContext("stereo pipeline");
  c->m_pipeline.emplace(std::move(*pipeline));
  return c;
}

Expected<slad::Slad*> SladCampaign::SladFor(int grid_cells) {
  auto it = m_slad.find(grid_cells);
  if (it != m_slad.end()) return &it->second;
  slad::SladOptions o;
  o.elevation.grid_cells = grid_cells;
  o.lander_base_m = Nominal::kBaseM;
  o.max_slope_rad = DegToRad(Nominal::kMaxSlopeDeg);
  o.max_roughness_m = Nominal::kMaxRoughnessM;
  o.dynamic_roughness = !m_options.fixed_roughness;
  o.noise.focal_px = m_pipeline->rectified().focal_px;  // at the pyramid level
  o.noise.baseline_m = m_pipeline->rectified().baseline_m;
  o.noise.frames = m_options.frames;
  auto s = slad::Slad::Create(o);
  if (!s) return s.error().WithContext("SLAD");
  return &m_slad.emplace(grid_cells, std::move(*s)).first->second;
}

// A camera hovering over the trial's pose has long since settled its auto-exposure: its steady
// state is what the trial's frames are taken at. The controller corrects the whole error of
// each metering frame here (adaptation 1, its shutter limits as in flight), so two metering
// frames settle it: the second corrects what clipping and quantisation left of the first.
Status SladCampaign::SettleExposure(sim::StereoRenderer* renderer, const sim::VehiclePose& pose,
                                    TrialRecord* rec) {
  constexpr int kMeteringFrames = 2;
  constexpr std::uint64_t kFirstMeteringFrame = 1000;  // sensor noise apart from the frames'
  const auto in_context = [](const Status& st) {
    return st ? st : Status(st.error().WithContext("exposure"));
  };
  rec->exposure = m_options.ExposureName();
  rec->exposure_gain = 1;
  if (!m_options.auto_exposure) return in_context(renderer->SetExposureGain(1));
  sim::AutoExposureOptions o;
  o.adaptation = 1;
  auto exposure = sim::AutoExposure::Create(o);
  if (!exposure) return exposure.error().WithContext("exposure");
  for (int k = 0; k < kMeteringFrames; ++k) {
    PALACE_RETURN_IF_ERROR(in_context(renderer->SetExposureGain(exposure->gain())));
    PALACE_RETURN_IF_ERROR(in_context(
        renderer->RenderInto(pose, kFirstMeteringFrame + static_cast<std::uint64_t>(k), &m_frame)));
    exposure->Update(m_frame.left.grey_u8);
  }
  rec->exposure_gain = exposure->gain();
  return in_context(renderer->SetExposureGain(exposure->gain()));
}

Status SladCampaign::RangeFrames(sim::StereoRenderer* renderer, const sim::VehiclePose& pose,
                                 std::chrono::steady_clock::time_point render_start,
                                 TrialRecord* rec, double* measured_sigma) {
  // Stereo on each frame (hovering: the same pose, each frame its own sensor noise); frames
  // after the first are rendered and ranged first, so m_frame and m_stereo end as frame 0's.
  const int frames = m_options.frames;
  m_frame_ranges.resize(static_cast<std::size_t>(frames));
  double stereo_ms = 0;
  *measured_sigma = 0;
  for (int k = frames - 1; k >= 0; --k) {
    if (Status st = renderer->RenderInto(pose, static_cast<std::uint64_t>(k), &m_frame); !st)
      return st.error().WithContext("render");
    const auto t_stereo = Clock::now();
    if (Status st = m_pipeline->Compute(m_frame.left.grey_u8, m_frame.right.grey_u8, &m_stereo);
        !st)
      return st.error().WithContext("stereo");
    stereo_ms += MsSince(t_stereo);
    *measured_sigma += m_stereo.refine.disparity_sigma_px / frames;  // NaN if any has none
    if (frames > 1) m_stereo.range.range_m.copyTo(m_frame_ranges[static_cast<std::size_t>(k)]);
  }
  rec->render_ms = MsSince(render_start) - stereo_ms;
  rec->stereo_ms = stereo_ms / frames;
  rec->stereo_density = m_stereo.density;
  rec->frames = frames;
  rec->paths = m_options.stereo_paths;
  rec->noise_model = m_options.NoiseModelName();
  rec->ground_texture = std::filesystem::path(m_options.ground_texture).filename().string();
  if (std::isfinite(*measured_sigma)) rec->measured_disparity_sigma_px = *measured_sigma;
  rec->palace_build = tools::BuildVersion();
  if (frames > 1) {
    if (Status st = stereo::AverageRanges(m_frame_ranges, &m_range); !st)
      return st.error().WithContext("stereo");
  } else {
    m_range = m_stereo.range.range_m;
  }
  return Status::Ok();
}

Expected<slad::SladSite> SladCampaign::FindSite(slad::Slad* slad, int grid_cells,
                                                const camera::CahvorModel& rect_left,
                                                const slad::ViewGeometry& view,
                                                double measured_sigma, TrialRecord* rec) {
  const double in_force = m_options.calibrated_noise || !std::isfinite(measured_sigma)
                              ? std::numeric_limits<double>::quiet_NaN()
                              : measured_sigma;
  if (Status st = slad->SetMeasuredDisparitySigma(in_force); !st)
    return st.error().WithContext("SLAD");
  if (m_warm.insert(grid_cells).second) {
    // The first run of a grid size allocates its maps: run it once untimed (Fig. 4.19 wants
    // the time per frame of a running system).
    (void)slad->Run(m_range, rect_left, view);
  }
  const auto t_slad = Clock::now();
  auto site = slad->Run(m_range, rect_left, view);
  rec->slad_ms = MsSince(t_slad);
  if (!site) return site.error().WithContext("SLAD");
  rec->found = site->found;
  rec->reason = site->reason;
  rec->descend = site->descend;
  rec->confidence = site->confidence;
  rec->roughness_limit_m = site->roughness_limit_m;
  rec->disparity_sigma_px = site->disparity_sigma_px;
  return site;
}

Status SladCampaign::JudgeAgainstTruth(const sim::World& world, const sim::StereoRenderer& renderer,
                                       const slad::SladSite& site, TrialRecord* rec,
                                       sim::ImageLandingTruth* image) {
  // The truth over what the left camera sees, with the same lander limits.
  const auto t0 = Clock::now();
  auto grid = eval::TruthGridFor(world, m_frame.left.point_ned, m_options.truth_cell_m,
                                 Nominal::kBaseM, kMaxTruthGridM);
  if (!grid) return grid.error().WithContext("truth");
  const sim::LanderSpec lander{Nominal::kBaseM, DegToRad(Nominal::kMaxSlopeDeg),
                               Nominal::kMaxRoughnessM};
  auto truth = sim::ComputeLandingTruth(world, lander, *grid);
  if (!truth) return truth.error().WithContext("truth");
  *image = sim::LandingTruthInImage(*truth, m_frame.left.point_ned);
  rec->truth_safe_cells = truth->safe_cells();
  const stereo::StereoOptions& so = m_pipeline->options();
  const double border_px = eval::StereoBorderPx(std::max(so.match.window_px, so.refine.window_px),
                                                m_options.pyramid_level);
  auto visible = eval::BestVisibleSafeSite(*truth, *image, m_frame.rig, renderer.ray_caster(),
                                           m_options.truth_stride, border_px);
  if (!visible) return visible.error().WithContext("truth");
  if (*visible) rec->truth_visible_clearance_m = (*visible)->clearance_m;
  rec->truth_safe_visible = rec->truth_visible_clearance_m.has_value();
  const double half_base = 0.5 * Nominal::kBaseM;
  rec->truth_margin_m = rec->truth_safe_visible
                            ? *rec->truth_visible_clearance_m - half_base
                            : std::max(0.0, half_base - truth->best_clearance_m());
  rec->truth_ms = MsSince(t0);

  // The verdict.
  if (site.found) {
    rec->pixel = site.pixel;
    // point_level: NED axes from the left camera centre, which the posed model has in the
    // inertial frame.
    const Eigen::Vector3d point = m_frame.rig.left.C() + site.point_level;
    rec->world_ne = Eigen::Vector2d(point.x(), point.y());
    rec->site_down_m = point.z();
  }
  // (rec->world_ne: none when SLAD found no site.)
  auto verdict = eval::JudgeTrial(*truth, rec->world_ne, rec->truth_safe_visible);
  if (!verdict) return verdict.error().WithContext("verdict");
  rec->outcome = verdict->outcome;
  rec->site_clearance_m = verdict->site_clearance_m;
  return Status::Ok();
}

Status SladCampaign::RectifyLeftForPictures() {
  PALACE_RETURN_IF_ERROR(stereo::PyramidReduce(m_frame.left.grey_u8, m_options.pyramid_level,
                                               &m_reduced, &m_reduce_buffers));
  return m_pipeline->rectified().left_table.Apply(m_reduced, &m_rectified_left);
}

TrialPictures SladCampaign::PicturesOf(const TrialRecord& rec, const cv::Mat& truth_safe_u8,
                                       const slad::Slad* slad, const slad::SladSite* site,
                                       const camera::CahvorModel& rect_left) const {
  TrialPictures pictures;
  pictures.rectified_left = m_rectified_left;
  pictures.raw_left = m_frame.left.grey_u8;
  pictures.raw_right = m_frame.right.grey_u8;
  pictures.left_model = m_rig.left;
  pictures.right_model = m_rig.right;
  pictures.truth_safe_u8 = truth_safe_u8;
  if (rec.world_ne) {
    Eigen::Vector2d q;
    const Eigen::Vector3d p(rec.world_ne->x(), rec.world_ne->y(), *rec.site_down_m);
    if (m_frame.rig.left.Project(p, &q)) pictures.site_in_raw = q;
  }
  pictures.slad = slad;
  pictures.range_m = m_range;
  pictures.rectified_left_model = rect_left;
  pictures.site = site;
  return pictures;
}

Expected<TrialRecord> SladCampaign::Run(const TrialTask& task) {
  const Condition& c = task.condition;
  TrialRecord rec;
  rec.condition = c.id;
  rec.experiment = c.experiment;
  rec.value = c.value;
  rec.trial = task.trial;
  rec.seed = TrialSeed(m_options.seed, c.id, task.trial);
  rec.campaign_seed = m_options.seed;
  rec.trials_per_condition = m_options.trials;
  rec.pyramid_level = m_options.pyramid_level;
  rec.outcome = Outcome::kError;
  // A problem of the trial: recorded as its outcome, the error naming the stage.
  const auto fail = [&rec](const Error& e) {
    rec.outcome = Outcome::kError;
    rec.error = e.message;
    return rec;
  };

  // The scene and the viewpoint.
  SplitMix rng(rec.seed);
  rec.lot_seed = static_cast<std::uint32_t>(rng.Next() >> 32);
  const sim::LotOptions lot_options = TrialLotOptions(c, rec.lot_seed, m_options);
  auto lot = sim::GenerateParkingLot(lot_options);
  if (!lot) return fail(lot.error().WithContext("parking lot"));
  const sim::VehiclePose pose = TrialPose(c, lot_options.view_center_ne_m, &rng);
  rec.position_ned_m = pose.p_inertial_m;
  rec.attitude_deg =
      Eigen::Vector3d(RadToDeg(pose.attitude.roll_rad), RadToDeg(pose.attitude.pitch_rad),
                      RadToDeg(pose.attitude.yaw_rad));
  if (Status st = sim::ValidatePose(pose); !st) return fail(st.error().WithContext("viewpoint"));

  // The scene's renderer, then its frames.
  const auto render_start = Clock::now();
  sim::StereoRenderer::Options render_options;
  render_options.backend = m_options.backend;
  render_options.sensor.noise_sigma_dn = m_options.noise_sigma_dn;
  render_options.supersample = m_options.supersample;
  render_options.seed = rec.seed;
  auto renderer = sim::StereoRenderer::Create(lot->world, m_rig, render_options);
  if (!renderer) return renderer.error().WithContext("renderer");  // no GL: nothing will run
  double measured_sigma = 0;
  if (Status st = SettleExposure(renderer->get(), pose, &rec); !st) return fail(st.error());
  if (Status st = RangeFrames(renderer->get(), pose, render_start, &rec, &measured_sigma); !st)
    return fail(st.error());
  auto slad = SladFor(c.grid_cells);
  if (!slad) return slad.error();
  const camera::CahvorModel rect_left(m_pipeline->rectified().left);
  const slad::ViewGeometry view{pose.attitude, m_rig.camera_pitch_rad};
  auto site = FindSite(*slad, c.grid_cells, rect_left, view, measured_sigma, &rec);
  if (!site) return fail(site.error());
  sim::ImageLandingTruth image;
  if (Status st = JudgeAgainstTruth(lot->world, **renderer, *site, &rec, &image); !st)
    return fail(st.error());

  if (!m_options.pictures_dir.empty() &&
      (m_options.pictures_of_all || rec.outcome != Outcome::kSuccess)) {
    if (Status st = RectifyLeftForPictures(); !st) return fail(st.error().WithContext("pictures"));
    const TrialPictures pictures = PicturesOf(rec, image.safe_u8, *slad, &*site, rect_left);
    const std::string name = c.id + "_" + std::to_string(task.trial);
    if (Status st = WriteTrialPictures(std::filesystem::path(m_options.pictures_dir) / name,
                                       pictures, rec, Nominal::kBaseM);
        !st)
      return st.error();  // the disk is full or unwritable: the campaign cannot go on
  }
  return rec;
}

}  // namespace palace::campaign
