#include "palace/slad/slad.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "palace/core/time.hpp"

namespace palace::slad {
namespace {

Error Fail(const std::string& message) {
  return Error{ErrorCode::kInvalidArgument, "slad: " + message};
}

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

// The footprint check of one candidate cell: every cell of the disk known, the plane over the
// disk within the slope limit, every cell within the roughness limit of it.
struct FootprintCheck {
  bool ok = false;
  std::string why;
  double slope_rad = 0, roughness_m = 0, limit_m = 0, plane_m = 0;
};

FootprintCheck CheckFootprint(const ElevationMap& map, const HazardMaps& maps, int r0, int c0,
                              double base_m, double max_slope_rad, double margin) {
  FootprintCheck f;
  const int N = map.cells();
  const double radius = 0.5 * base_m / map.cell_m;
  const int reach = static_cast<int>(std::ceil(radius));
  if (r0 - reach < 0 || c0 - reach < 0 || r0 + reach >= N || c0 + reach >= N) {
    f.why = "footprint leaves the map";
    return f;
  }
  double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int dr = -reach; dr <= reach; ++dr) {
    const float* z = maps.filled_m.ptr<float>(r0 + dr);
    for (int dc = -reach; dc <= reach; ++dc) {
      if (dr * dr + dc * dc > radius * radius) continue;
      const double v = z[c0 + dc];
      if (!std::isfinite(v)) {
        f.why = "footprint not fully seen";
        return f;
      }
      const double x = dc, y = dr;
      const double add[9] = {1, x, y, v, x * x, x * y, y * y, x * v, y * v};
      for (int k = 0; k < 9; ++k)
        m[k] += add[k];
    }
  }
  const double n = m[0];
  const double mx = m[1] / n, my = m[2] / n, mz = m[3] / n;
  const double cxx = m[4] / n - mx * mx, cxy = m[5] / n - mx * my, cyy = m[6] / n - my * my;
  const double cxz = m[7] / n - mx * mz, cyz = m[8] / n - my * mz;
  const double det = cxx * cyy - cxy * cxy;
  const double gx = (cxz * cyy - cyz * cxy) / det, gy = (cyz * cxx - cxz * cxy) / det;
  f.slope_rad = std::atan(std::hypot(gx, gy) / map.cell_m);
  f.plane_m = mz - gx * mx - gy * my;
  if (!(f.slope_rad <= (1.0 - margin) * max_slope_rad)) {
    f.why = "footprint slope " + std::to_string(RadToDeg(f.slope_rad)) + " deg";
    return f;
  }
  double worst_excess = -1e9;
  int worst_dr = 0, worst_dc = 0;
  for (int dr = -reach; dr <= reach; ++dr) {
    const float* s = maps.smoothed_m.ptr<float>(r0 + dr);
    const float* lim = maps.roughness_limit_m.ptr<float>(r0 + dr);
    for (int dc = -reach; dc <= reach; ++dc) {
      if (dr * dr + dc * dc > radius * radius) continue;
      const double dev =
          std::abs(static_cast<double>(s[c0 + dc]) - (f.plane_m + gx * dc + gy * dr));
      f.roughness_m = std::max(f.roughness_m, dev);
      f.limit_m = std::max(f.limit_m, static_cast<double>(lim[c0 + dc]));
      // A NaN limit (too noisy to judge) fails the check too.
      const double allowed = (1.0 - margin) * static_cast<double>(lim[c0 + dc]);
      const double excess = std::isnan(allowed) ? 1.0 : dev - allowed;
      if (excess > worst_excess) {
        worst_excess = excess;
        worst_dr = dr;
        worst_dc = dc;
      }
    }
  }
  if (worst_excess > 0) {
    // Where in the disk (rows run south, columns east), so a person can find it on the maps.
    f.why = "footprint roughness " + Metres(f.roughness_m) +
            " within its margin of the limit, worst " + Metres(-worst_dr * map.cell_m) +
            " north and " + Metres(worst_dc * map.cell_m) + " east of its centre";
    return f;
  }
  f.ok = true;
  return f;
}

}  // namespace

double RangeNoiseModel::FrameFactor() const {
  const double n = frames;
  return std::sqrt((1.0 + (n - 1.0) * frame_correlation) / n);
}

double RangeNoiseModel::DisparitySigma_px() const {
  return std::isfinite(measured_disparity_sigma_px)
             ? std::max(disparity_sigma_px, measured_disparity_sigma_px)
             : disparity_sigma_px;
}

double RangeNoiseModel::RangeSigma_m(double range_m) const {
  return range_m * range_m * DisparitySigma_px() / (focal_px * baseline_m) * FrameFactor();
}

Status ValidateSladOptions(const SladOptions& o) {
  PALACE_RETURN_IF_ERROR(ValidateElevationOptions(o.elevation));
  if (!(o.lander_base_m >= 0.2 && o.lander_base_m <= 30))
    return Fail("lander base must be 0.2..30 m");
  if (!(o.max_slope_rad > 0 && o.max_slope_rad < 1.3))
    return Fail("max slope must be in (0, 75) deg");
  if (!(o.max_roughness_m > 0 && o.max_roughness_m < 10))
    return Fail("max roughness must be in (0, 10) m");
  if (!(o.noise_k >= 0)) return Fail("noise k must be >= 0");
  if (!(o.max_roughness_limit_m >= o.max_roughness_m))
    return Fail("the roughness limit's ceiling must be >= the max roughness");
  if (o.noise.frames < 1 || o.noise.frames > 64 || !(o.noise.frame_correlation >= 0) ||
      !(o.noise.frame_correlation <= 1))
    return Fail("noise model: frames must be 1..64 and their correlation in [0, 1], got " +
                std::to_string(o.noise.frames) + " and " +
                std::to_string(o.noise.frame_correlation));
  if (!(o.noise.focal_px > 0) || !(o.noise.baseline_m > 0) || !(o.noise.disparity_sigma_px >= 0) ||
      !(o.noise.correlated_pixels >= 1) ||
      !(std::isnan(o.noise.measured_disparity_sigma_px) ||
        (o.noise.measured_disparity_sigma_px > 0 && o.noise.measured_disparity_sigma_px <= 10)))
    return Fail(
        "noise model: focal and baseline > 0, disparity sigma >= 0, correlated pixels >= 1, "
        "measured disparity sigma NaN or in (0, 10] px");
  if (!(o.margin_cells >= 0) || !(o.margin_pixels >= 0)) return Fail("margins must be >= 0");
  if (o.smoothing_cells != 0 &&
      (o.smoothing_cells < 1 || o.smoothing_cells % 2 == 0 || o.smoothing_cells > 63))
    return Fail("smoothing window must be 0 (automatic) or odd, 1..63 cells");
  if (o.max_candidates < 1 || o.max_candidates > 1000)
    return Fail("max candidates must be 1..1000");
  return Status::Ok();
}

Expected<Slad> Slad::Create(const SladOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateSladOptions(options));
  Slad s;
  s.m_options = options;
  return s;
}

Status Slad::SetMeasuredDisparitySigma(double sigma_px) {
  if (!std::isnan(sigma_px) && !(sigma_px > 0 && sigma_px <= 10))
    return Fail("measured disparity sigma must be NaN (none) or in (0, 10] px, got " +
                std::to_string(sigma_px));
  m_options.noise.measured_disparity_sigma_px = sigma_px;
  return Status::Ok();
}

Expected<SladSite> Slad::Run(const cv::Mat& range_m, const camera::CahvorModel& left_model,
                             const ViewGeometry& view, SladTimes* times) {
  const auto t0 = std::chrono::steady_clock::now();
  PALACE_RETURN_IF_ERROR(ValidateViewGeometry(view));
  if (range_m.empty()) {
    SladSite none;
    none.reason = "empty range map";
    return none;
  }
  if (range_m.type() != CV_32FC1) return Fail("range map must be one float channel");
  if (range_m.cols != left_model.size().width_px || range_m.rows != left_model.size().height_px)
    return Fail("range map is " + std::to_string(range_m.cols) + "x" +
                std::to_string(range_m.rows) + " but the camera model is " +
                std::to_string(left_model.size().width_px) + "x" +
                std::to_string(left_model.size().height_px));
  // The model's rays, once per model.
  const auto& a = left_model;
  const bool same = !m_rays.empty() && m_ray_model.C() == a.C() && m_ray_model.A() == a.A() &&
                    m_ray_model.H() == a.H() && m_ray_model.V() == a.V() &&
                    m_ray_model.O() == a.O() && m_ray_model.R() == a.R() &&
                    m_rays.cols == a.size().width_px && m_rays.rows == a.size().height_px;
  if (!same) {
    PALACE_RETURN_IF_ERROR(UnitRays(a, &m_rays));
    m_ray_model = a;
  }
  PALACE_RETURN_IF_ERROR(PointsFromRangeImage(range_m, m_rays, view, &m_points_level));
  return Timed(t0, range_m, left_model, view, times);
}

Expected<SladSite> Slad::Timed(std::chrono::steady_clock::time_point t0, const cv::Mat& ranges,
                               const camera::CahvorModel& left_model, const ViewGeometry& view,
                               SladTimes* times) {
  SladTimes local;
  SladTimes* t = times ? times : &local;
  t->points_ms = MsSince(t0);
  auto site = Decide(ranges, left_model, view, t);
  t->total_ms = MsSince(t0);
  return site;
}

Expected<SladSite> Slad::RunOnPoints(const cv::Mat& points_rig,
                                     const camera::CahvorModel& left_model,
                                     const ViewGeometry& view, SladTimes* times) {
  const auto t0 = std::chrono::steady_clock::now();
  PALACE_RETURN_IF_ERROR(ValidateViewGeometry(view));
  if (points_rig.empty()) {
    SladSite none;
    none.reason = "no points";
    return none;
  }
  PALACE_RETURN_IF_ERROR(
      PointsFromRigPoints(points_rig, left_model.C(), view, &m_points_level, &m_ranges));
  return Timed(t0, m_ranges, left_model, view, times);
}

// The stages of Decide: the elevation grid; the ground's scale (its typical range and pixel
// footprint), which sets the smoothing window and the distance margin; the roughness limit of
// every cell; the hazard maps; the site among the clear cells.
Expected<SladSite> Slad::Decide(const cv::Mat& ranges, const camera::CahvorModel& left_model,
                                const ViewGeometry& view, SladTimes* times) {
  const SladOptions& options = m_options;
  SladSite site;
  site.disparity_sigma_px = options.noise.DisparitySigma_px();
  auto t0 = std::chrono::steady_clock::now();
  ElevationOptions elevation = options.elevation;
  if (elevation.pixel_angle_rad == 0) elevation.pixel_angle_rad = 1.0 / options.noise.focal_px;
  const Status built = BuildElevationMap(m_points_level, ranges, elevation, &m_elevation);
  times->elevation_ms = MsSince(t0);
  if (!built) {
    if (built.error().code == ErrorCode::kNotFound) {
      site.reason = "no range data";
      return site;
    }
    return built.error();
  }
  t0 = std::chrono::steady_clock::now();
  GroundScale ground;
  if (!MeasureGroundScale(&ground)) {
    site.reason = "no range data on the grid";
    return site;
  }
  const RoughnessLimitCount counted = FillRoughnessLimit(ground.smoothing_cells);
  HazardOptions hazard;
  hazard.lander_base_m = options.lander_base_m;
  hazard.max_slope_rad = options.max_slope_rad;
  hazard.max_roughness_m = options.max_roughness_m;
  hazard.roughness_limit_m = options.max_roughness_m;
  hazard.distance_margin_m =
      options.margin_cells * m_elevation.cell_m + options.margin_pixels * ground.typical_pixel_m;
  hazard.smoothing_cells = ground.smoothing_cells;
  PALACE_RETURN_IF_ERROR(ComputeHazardMaps(m_elevation, hazard, m_limit, &m_maps));
  times->hazard_ms = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  site.distance_margin_m = hazard.distance_margin_m;
  SelectSite(left_model, view, ground, counted, &site);
  times->select_ms = MsSince(t0);
  return site;
}

namespace {

// Ground area one pixel covers at range r with the ray at vertical cosine vc: (r / f)² / vc.
double PixelArea_m2(const RangeNoiseModel& noise, double range_m, double vertical_cos) {
  const double side = range_m / noise.focal_px;
  return side * side / std::max(0.1, vertical_cos);
}

// The noise limit at range r and vertical cosine vc for a Z̄ window of w cells.
double NoiseLimit_m(const SladOptions& options, double cell_m, double range_m, double vertical_cos,
                    int window_cells) {
  const double sigma_elev = options.noise.RangeSigma_m(range_m) * vertical_cos;
  const double pixels = (window_cells * cell_m) * (window_cells * cell_m) /
                        PixelArea_m2(options.noise, range_m, vertical_cos);
  const double independent = std::max(1.0, pixels / options.noise.correlated_pixels);
  return options.noise_k * sigma_elev / std::sqrt(independent);
}

}  // namespace

bool Slad::MeasureGroundScale(GroundScale* ground) {
  const int cells = m_elevation.cells();
  const double cell = m_elevation.cell_m;
  const SladOptions& options = m_options;
  // Median range of the seen cells (every fourth row and column).
  std::vector<float>& sample = m_sample;
  sample.clear();
  for (int r = 0; r < cells; r += 4) {
    const float* range = m_elevation.range_m.ptr<float>(r);
    for (int c = 0; c < cells; c += 4)
      if (std::isfinite(range[c])) sample.push_back(range[c]);
  }
  if (sample.empty()) return false;
  std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2),
                   sample.end());
  ground->typical_range_m = sample[sample.size() / 2];
  ground->typical_pixel_m = std::sqrt(PixelArea_m2(options.noise, ground->typical_range_m, 0.8));
  int smoothing = options.smoothing_cells;
  if (smoothing == 0) {
    // At least four pixel footprints, then widened (up to max_smoothing_m) until the noise
    // limit of the farther seen ground (the 75th percentile range) fits under the ceiling.
    smoothing =
        std::clamp(static_cast<int>(std::lround(4.0 * ground->typical_pixel_m / cell)) | 1, 3, 63);
    std::nth_element(sample.begin(),
                     sample.begin() + static_cast<std::ptrdiff_t>(3 * sample.size() / 4),
                     sample.end());
    const double far_range = sample[3 * sample.size() / 4];
    while (options.dynamic_roughness && smoothing + 2 <= 63 &&
           (smoothing + 2) * cell <= options.max_smoothing_m &&
           NoiseLimit_m(options, cell, far_range, 0.8, smoothing) > options.max_roughness_limit_m)
      smoothing += 2;
  }
  ground->smoothing_cells = smoothing;
  return true;
}

// The dynamic roughness limit per cell (see the header): NoiseLimit_m in floats with its
// constants taken out of the loop (in doubles it was a third of the hazard stage's time),
// k·σ_d r² vc / (f b) / √max(1, (w·cell·f)² max(0.1, vc) / (r² n_c)).
Slad::RoughnessLimitCount Slad::FillRoughnessLimit(int smoothing_cells) {
  const SladOptions& options = m_options;
  const int cells = m_elevation.cells();
  m_limit.create(cells, cells, CV_32FC1);
  RoughnessLimitCount count;
  const auto sigma_k = static_cast<float>(options.noise_k * options.noise.DisparitySigma_px() *
                                          options.noise.FrameFactor() /
                                          (options.noise.focal_px * options.noise.baseline_m));
  const double window_px = smoothing_cells * m_elevation.cell_m * options.noise.focal_px;
  const auto pixels_k = static_cast<float>(window_px * window_px / options.noise.correlated_pixels);
  const auto r_max = static_cast<float>(options.max_roughness_m);
  const auto ceiling = static_cast<float>(options.max_roughness_limit_m);
  constexpr float kNanLimit = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < cells; ++r) {
    const float* range = m_elevation.range_m.ptr<float>(r);
    const float* vc = m_elevation.vertical_cos.ptr<float>(r);
    float* limit = m_limit.ptr<float>(r);
    for (int c = 0; c < cells; ++c) {
      const float z = range[c];
      float l = r_max;
      if (std::isfinite(z)) {
        ++count.known;
        if (options.dynamic_roughness) {
          const float z2 = z * z;
          const float independent = std::max(1.0f, pixels_k * std::max(0.1f, vc[c]) / z2);
          l = std::max(l, sigma_k * z2 * vc[c] / std::sqrt(independent));
          if (l > ceiling) {  // too noisy to see what matters: not judged
            l = kNanLimit;
            ++count.noisy;
          }
        }
      }
      limit[c] = l;
    }
  }
  return count;
}

// A "no site" answer reports the limit the seen ground was judged with: the median over the
// cells with a finite one (every fourth row and column), NaN where none was judged.
double Slad::JudgedRoughnessLimit() {
  const int cells = m_elevation.cells();
  std::vector<float>& sample = m_sample;
  sample.clear();
  for (int r = 0; r < cells; r += 4) {
    const float* limit = m_limit.ptr<float>(r);
    const float* range = m_elevation.range_m.ptr<float>(r);
    for (int c = 0; c < cells; c += 4)
      if (std::isfinite(range[c]) && std::isfinite(limit[c])) sample.push_back(limit[c]);
  }
  if (sample.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
  std::nth_element(sample.begin(), mid, sample.end());
  return static_cast<double>(*mid);
}

// Candidates: the lowest smoothed cost among cells clear by D_min, each suppressing its
// footprint's neighbourhood; the first whose footprint passes is the site.
void Slad::SelectSite(const camera::CahvorModel& left_model, const ViewGeometry& view,
                      const GroundScale& ground, const RoughnessLimitCount& counted,
                      SladSite* site) {
  const SladOptions& options = m_options;
  const int cells = m_elevation.cells();
  m_clear.clear();
  double best_clearance = 0;
  int roomiest = -1;
  for (int r = 0; r < cells; ++r) {
    const float* cost = m_maps.cost.ptr<float>(r);
    const float* dist = m_maps.distance_m.ptr<float>(r);
    for (int c = 0; c < cells; ++c) {
      if (static_cast<double>(dist[c]) > best_clearance) {
        best_clearance = static_cast<double>(dist[c]);
        roomiest = r * cells + c;
      }
      if (cost[c] < 1.0f) m_clear.push_back(r * cells + c);
    }
  }
  if (m_clear.empty()) {
    site->reason = "no clear area: the roomiest spot has " + Metres(best_clearance) +
                   " to the nearest hazard or unseen ground, the lander needs " +
                   Metres(m_maps.d_min_m);
    site->descend = counted.noisy > counted.known / 2;
    if (site->descend && roomiest >= 0) {
      // Where a closer look is most promising: the roomiest spot (row, col, point_level).
      site->row = roomiest / cells;
      site->col = roomiest % cells;
      const Eigen::Vector2d ne = m_elevation.CellCenter(site->row, site->col);
      const float up = m_elevation.elevation_m.at<float>(site->row, site->col);
      site->point_level =
          Eigen::Vector3d(ne.x(), ne.y(), std::isfinite(up) ? -static_cast<double>(up) : 0.0);
    }
    if (site->descend)
      site->reason += "; the range noise at " + Metres(ground.typical_range_m) +
                      " hides obstacles lower than the " + Metres(options.max_roughness_limit_m) +
                      " the roughness limit may reach on " +
                      std::to_string(100 * counted.noisy / std::max(1, counted.known)) +
                      " % of the seen ground: descend";
    site->roughness_limit_m = JudgedRoughnessLimit();
    return;
  }
  const double suppress = 0.5 * options.lander_base_m / m_elevation.cell_m;
  std::vector<int>& taken = m_taken;
  taken.clear();
  std::string last_failure;
  const Eigen::Matrix3d R_level_from_rig = view.RLevelFromRig();
  for (int k = 0; k < options.max_candidates; ++k) {
    const int best = NextCandidate(suppress);
    if (best < 0) break;
    taken.push_back(best);
    ++site->candidates_checked;
    const int r0 = best / cells, c0 = best % cells;
    const FootprintCheck f = CheckFootprint(m_elevation, m_maps, r0, c0, options.lander_base_m,
                                            options.max_slope_rad, options.constraint_margin);
    if (!f.ok) {
      last_failure = f.why;
      continue;
    }
    const Eigen::Vector2d ne = m_elevation.CellCenter(r0, c0);
    const Eigen::Vector3d p_level(ne.x(), ne.y(), -f.plane_m);
    const Eigen::Vector3d p_rig = left_model.C() + R_level_from_rig.transpose() * p_level;
    Eigen::Vector2d q;
    if (!left_model.Project(p_rig, &q)) {
      last_failure = "site does not project into the image";
      continue;
    }
    site->found = true;
    site->pixel = q;
    site->point_level = p_level;
    site->row = r0;
    site->col = c0;
    site->slope_rad = f.slope_rad;
    site->roughness_m = f.roughness_m;
    site->roughness_limit_m = f.limit_m;
    site->clearance_m = m_maps.distance_m.at<float>(r0, c0);
    const double half = 0.5 * options.lander_base_m;
    const double m_slope = 1.0 - f.slope_rad / options.max_slope_rad;
    const double m_rough = 1.0 - f.roughness_m / f.limit_m;
    const double m_dist = std::min(1.0, (site->clearance_m - half) / half);
    site->confidence = std::clamp(
        std::min({m_slope, m_rough, m_dist}) * options.max_roughness_m / f.limit_m, 1e-3, 1.0);
    return;
  }
  site->reason = "no candidate passed the footprint check (" +
                 std::to_string(site->candidates_checked) + " tried; last: " + last_failure + ")";
  site->roughness_limit_m = JudgedRoughnessLimit();
}

// The clear cell of lowest smoothed cost not within `suppress` cells of a candidate already
// tried (m_taken); -1 when none is left.
int Slad::NextCandidate(double suppress_cells) const {
  const int cells = m_elevation.cells();
  int best = -1;
  float best_cost = 2.0f;
  for (int idx : m_clear) {
    const float v = m_maps.smoothed_cost.at<float>(idx / cells, idx % cells);
    if (v >= best_cost) continue;
    bool near = false;
    for (int t : m_taken) {
      const double dr = idx / cells - t / cells, dc = idx % cells - t % cells;
      if (dr * dr + dc * dc < suppress_cells * suppress_cells) {
        near = true;
        break;
      }
    }
    if (!near) {
      best = idx;
      best_cost = v;
    }
  }
  return best;
}

}  // namespace palace::slad
