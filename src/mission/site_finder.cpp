#include "palace/mission/site_finder.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "palace/slad/map_images.hpp"

namespace palace::mission {

Expected<std::unique_ptr<SiteFinder>> SiteFinder::Create(const RigGeometry& rig,
                                                         const SiteFinderOptions& options) {
  std::unique_ptr<SiteFinder> f(new SiteFinder(rig, options));
  stereo::StereoOptions so;
  so.pyramid_level = options.pyramid_level;
  const int width = rig.left.size().width_px >> options.pyramid_level;
  // Disparities down to about 4 m for the built-in 1 m baseline (a sixth of the width), a
  // multiple of 16 as the matcher wants.
  so.match.max_disparity = std::max(32, (width / 5) / 16 * 16);
  auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, so);
  if (!pipeline) return pipeline.error().WithContext("site finder: stereo");
  f->m_pipeline.emplace(std::move(*pipeline));
  slad::SladOptions o;
  o.elevation.grid_cells = options.grid_cells;
  o.lander_base_m = options.lander_base_m;
  o.max_slope_rad = options.max_slope_rad;
  o.max_roughness_m = options.max_roughness_m;
  o.noise.focal_px = f->m_pipeline->rectified().focal_px;
  o.noise.baseline_m = f->m_pipeline->rectified().baseline_m;
  auto s = slad::Slad::Create(o);
  if (!s) return s.error().WithContext("site finder: SLAD");
  f->m_slad.emplace(std::move(*s));
  if (options.worker_thread) f->m_worker = std::thread([p = f.get()] { p->WorkerLoop(); });
  return f;
}

SiteFinder::~SiteFinder() {
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_stop = true;
  }
  m_cv.notify_all();
  if (m_worker.joinable()) m_worker.join();
}

Status SiteFinder::Submit(const SiteRequest& request) {
  if (request.left.empty() || request.right.empty() ||
      request.left.cols != m_rig.left.size().width_px ||
      request.left.rows != m_rig.left.size().height_px ||
      request.right.size() != request.left.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "site finder: the stereo pair is not of the rig's size");
  SiteRequest copy;
  copy.exposure_t_us = request.exposure_t_us;
  copy.attitude = request.attitude;
  copy.p_body_inertial_m = request.p_body_inertial_m;
  copy.check_inertial_m = request.check_inertial_m;
  request.left.copyTo(copy.left);
  request.right.copyTo(copy.right);
  if (!m_options.worker_thread) {
    if (m_running || m_answer)
      return MakeError(ErrorCode::kFailedPrecondition, "site finder: an analysis is pending");
    m_answer = Analyse(copy);
    return Status::Ok();
  }
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_running || m_job || m_answer)
      return MakeError(ErrorCode::kFailedPrecondition, "site finder: an analysis is pending");
    m_job = std::move(copy);
    m_running = true;
  }
  m_cv.notify_all();
  return Status::Ok();
}

bool SiteFinder::busy() const {
  std::lock_guard<std::mutex> lock(m_mutex);
  return m_running;
}

std::optional<SiteAnswer> SiteFinder::Poll() {
  std::lock_guard<std::mutex> lock(m_mutex);
  std::optional<SiteAnswer> a = std::move(m_answer);
  m_answer.reset();
  return a;
}

std::optional<SiteAnswer> SiteFinder::Wait(int timeout_ms) {
  std::unique_lock<std::mutex> lock(m_mutex);
  m_cv.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                [this] { return m_answer.has_value() || (!m_running && !m_job); });
  std::optional<SiteAnswer> a = std::move(m_answer);
  m_answer.reset();
  return a;
}

void SiteFinder::WorkerLoop() {
  std::unique_lock<std::mutex> lock(m_mutex);
  while (true) {
    m_cv.wait(lock, [this] { return m_stop || m_job.has_value(); });
    if (m_stop) return;
    SiteRequest job = std::move(*m_job);
    m_job.reset();
    lock.unlock();
    SiteAnswer answer = Analyse(job);
    lock.lock();
    m_answer = std::move(answer);
    m_running = false;
    m_cv.notify_all();
  }
}

// The check point's footprint and margin (d_min_m round its cell) on SLAD's maps, seen hazards
// only: from a glide step the view barely holds the footprint, and counting unseen ground as a
// hazard (as the site search must) made the view's own edge the "hazard" (17 of 75 campaign
// missions aborted needlessly). Judged when at least half the disk is seen.
void SiteFinder::JudgeCheckPoint(int row, int col, SiteAnswer* a) const {
  const slad::HazardMaps& maps = m_slad->maps();
  const double cell_m = m_slad->elevation().cell_m, reach_m = maps.d_min_m;
  const int k = static_cast<int>(std::ceil(reach_m / cell_m));
  const int n = maps.hazard.rows;
  double nearest_m = std::numeric_limits<double>::infinity();
  int seen = 0, total = 0;
  for (int dr = -k; dr <= k; ++dr)
    for (int dc = -k; dc <= k; ++dc) {
      const double d_m = std::hypot(dr, dc) * cell_m;
      if (d_m > reach_m) continue;
      ++total;
      const int r = row + dr, c = col + dc;
      if (r < 0 || c < 0 || r >= n || c >= n || !std::isfinite(maps.filled_m.at<float>(r, c)))
        continue;
      ++seen;
      if (maps.hazard.at<std::uint8_t>(r, c) != 0) nearest_m = std::min(nearest_m, d_m);
    }
  a->check_seen = total > 0 && 2 * seen >= total;
  a->check_clearance_m = std::min(nearest_m, reach_m);
  a->check_safe = a->check_seen && !(nearest_m <= reach_m);
}

SiteAnswer SiteFinder::Analyse(const SiteRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  SiteAnswer a;
  a.exposure_t_us = request.exposure_t_us;
  a.left = request.left;  // the job's own copy
  if (Status st = m_pipeline->Compute(request.left, request.right, &m_stereo); !st) {
    a.error = "stereo: " + st.error().message;
    return a;
  }
  a.stereo_density = m_stereo.density;
  const camera::CahvorModel rect_left(m_pipeline->rectified().left);
  const slad::ViewGeometry view{request.attitude, m_rig.camera_pitch_rad};
  auto site = m_slad->Run(m_stereo.range.range_m, rect_left, view);
  a.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!site) {
    a.error = "SLAD: " + site.error().message;
    return a;
  }
  a.ok = true;
  a.site = *site;
  if (m_options.keep_maps)
    a.safe_landing_map = slad::RenderSafeLandingMap(m_slad->elevation(), m_slad->maps(), *site,
                                                    m_options.lander_base_m);
  a.descend = site->descend;  // too high to judge
  // point_level: NED axes from the left camera's centre (R_level_from_rig = E · R_body_from_rig).
  const Eigen::Matrix3d R_inertial_from_body = RInertialFromBody(request.attitude);
  const Eigen::Vector3d c_left_inertial =
      request.p_body_inertial_m + R_inertial_from_body * (m_rig.T_body_from_rig * m_rig.left.C());
  int row = 0, col = 0;
  if (request.check_inertial_m &&
      m_slad->elevation().CellAt((*request.check_inertial_m - c_left_inertial).head<2>(), &row,
                                 &col))
    JudgeCheckPoint(row, col, &a);
  if (!site->found && !(site->descend && site->row >= 0)) return a;
  if (!site->found) {  // "descend": the roomiest spot, where to look closer
    a.look_inertial_m = c_left_inertial + site->point_level;
    return a;
  }
  a.site_inertial_m = c_left_inertial + site->point_level;
  // The raw left image's pixel of the site, for the tracker.
  const Eigen::Vector3d p_rig =
      m_rig.T_body_from_rig.Inverse() *
      (R_inertial_from_body.transpose() * (a.site_inertial_m - request.p_body_inertial_m));
  Eigen::Vector2d q;
  if (m_rig.left.Project(p_rig, &q)) a.site_left_px = q;
  return a;
}

}  // namespace palace::mission
