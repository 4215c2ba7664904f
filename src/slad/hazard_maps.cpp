#include "palace/slad/hazard_maps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "palace/slad/grid_filters.hpp"

namespace palace::slad {
namespace {

constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
constexpr std::uint8_t kFringe = 2;  // hazard map value while a cell's fringe test is pending

Status HazardError(const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, message);
}

// Unknown ground that can hide a hazard, and the rest judged from its neighbours. SLAD resolves
// obstacles down to its Z̄ window (half: its half-width, cells): a narrower one is averaged over
// the window by its share of it even where it is seen. So an unknown cell no (2·half + 1)² square
// of wholly unknown cells covers lies in a gap narrower than the smallest obstacle SLAD guards
// against (isolated invalid pixels, removed speckles, thin slivers): it takes the mean of the
// known cells in its own window (some are known there, or that window would be such a square)
// and is judged as ground. The cells such squares cover (an opening of the unknown cells) stay
// unknown: hazard. Cells beyond the grid count as unknown.
void FillSmallGaps(const cv::Mat& z, int half, HazardMaps* out) {
  const int N = z.rows;
  z.copyTo(out->filled_m);
  cv::Mat& known = out->fringe_source;  // scratch here; FitPlanesAndMarkHazards writes it later
  known.create(N, N, CV_8UC1);
  for (int r = 0; r < N; ++r) {
    const float* zr = z.ptr<float>(r);
    std::uint8_t* k = known.ptr<std::uint8_t>(r);
    for (int c = 0; c < N; ++c)
      k[c] = std::isfinite(zr[c]) ? 1 : 0;
  }
  // Squares of wholly unknown cells: their centres have no known cell within ±half.
  detail::DilateSquare(known, half, &out->near_source, &out->row_any, &out->column_counts);
  for (int r = 0; r < N; ++r) {
    std::uint8_t* core = out->near_source.ptr<std::uint8_t>(r);
    for (int c = 0; c < N; ++c)
      core[c] = core[c] ? 0 : 1;
  }
  detail::DilateSquare(out->near_source, half, &out->hides_hazard, &out->row_any,
                       &out->column_counts);
  for (int r = 0; r < N; ++r) {
    const std::uint8_t* k = known.ptr<std::uint8_t>(r);
    const std::uint8_t* hides = out->hides_hazard.ptr<std::uint8_t>(r);
    float* f = out->filled_m.ptr<float>(r);
    for (int c = 0; c < N; ++c) {
      if (k[c] || hides[c]) continue;
      float sum = 0;
      int n = 0;
      for (int rr = std::max(0, r - half); rr <= std::min(N - 1, r + half); ++rr) {
        const float* zr = z.ptr<float>(rr);
        for (int cc = std::max(0, c - half); cc <= std::min(N - 1, c + half); ++cc)
          if (std::isfinite(zr[cc])) {
            sum += zr[cc];
            ++n;
          }
      }
      if (n > 0) f[c] = sum / static_cast<float>(n);
    }
  }
}

// The least-squares plane of one cell's window from its moments (m[k][c]): gradient per cell
// (gx, gy) and the plane's value (relative to the reference elevation) at (x, y). False when
// the known cells lie on a line.
struct Plane {
  float gx, gy, at;
};
// Moments in WindowMoments' order: 1, v, x, y, xx, xy, yy, xv, yv.
inline bool FitPlane(const float* const m[detail::kPlaneMoments], int c, float x, float y,
                     Plane* p) {
  const float inv_n = 1.0f / m[0][c];
  const float mx = m[2][c] * inv_n, my = m[3][c] * inv_n, mz = m[1][c] * inv_n;
  const float cxx = m[4][c] * inv_n - mx * mx, cxy = m[5][c] * inv_n - mx * my;
  const float cyy = m[6][c] * inv_n - my * my;
  const float cxz = m[7][c] * inv_n - mx * mz, cyz = m[8][c] * inv_n - my * mz;
  const float det = cxx * cyy - cxy * cxy;
  if (!(det > 1e-3f)) return false;
  p->gx = (cxz * cyy - cyz * cxy) / det;
  p->gy = (cyz * cxx - cxz * cxy) / det;
  p->at = mz + p->gx * (x - mx) + p->gy * (y - my);
  return true;
}

// atan(t) for t ≥ 0 to 1e-5 rad (Abramowitz & Stegun 4.4.49 on [0, 1], π/2 − atan(1/t) above):
// libm's atanf was a sixth of the hazard maps' time.
inline float Atan(float t) {
  const bool big = t > 1.0f;
  const float u = big ? 1.0f / t : t, u2 = u * u;
  const float a =
      u *
      (0.9998660f + u2 * (-0.3302995f + u2 * (0.1801410f + u2 * (-0.0851330f + u2 * 0.0208351f))));
  return big ? 1.5707963f - a : a;
}

}  // namespace

Status ValidateHazardOptions(const HazardOptions& o) {
  if (!(o.lander_base_m >= 0.2 && o.lander_base_m <= 30))
    return HazardError("lander base must be 0.2..30 m");
  if (!(o.max_slope_rad > 0 && o.max_slope_rad < 1.3))
    return HazardError("max slope must be in (0, 75) deg");
  if (!(o.roughness_limit_m > 0) || !(o.max_roughness_m > 0))
    return HazardError("roughness limits must be > 0 m");
  if (!(o.distance_margin_m >= 0)) return HazardError("distance margin must be >= 0 m");
  if (o.smoothing_cells < 1 || o.smoothing_cells % 2 == 0 || o.smoothing_cells > 63)
    return HazardError("smoothing window must be odd, 1..63 cells");
  if (!(o.min_known_fraction > 0 && o.min_known_fraction <= 1))
    return HazardError("min known fraction must be in (0, 1]");
  if (!(o.clearance_weight >= 0)) return HazardError("clearance weight must be >= 0");
  if (!(o.roughness_window_m > 0)) return HazardError("roughness window must be > 0 m");
  return Status::Ok();
}

namespace {

// Reference elevation for the float sums: any known cell.
double ReferenceElevation(const cv::Mat& z) {
  const int N = z.rows;
  double z_ref = 0;
  for (int r = 0; r < N && z_ref == 0; r += 8)
    for (int c = 0; c < N; c += 8)
      if (std::isfinite(z.at<float>(r, c))) {
        z_ref = z.at<float>(r, c);
        break;
      }
  return z_ref;
}

// The windowed planes, row by row (half: the lander's window, r_half: the roughness plane's,
// in cells): the slope, roughness and local plane maps, and the hazard map with the cells
// that may be another hazard's fringe left at kFringe.
void FitPlanesAndMarkHazards(const cv::Mat& z, double z_ref, double cell, const HazardOptions& o,
                             int half, int r_half, HazardMaps* out) {
  const int N = z.rows;
  // Window sums of the plane moments, row by row: the lander's window (slope), the roughness
  // plane's window, and the Z̄ window (count and Σv only).
  const detail::MomentWindow windows[3] = {
      {half, detail::kPlaneMoments}, {r_half, detail::kPlaneMoments}, {o.smoothing_cells / 2, 2}};
  out->window_moments.Start(z, z_ref, windows, 3);
  out->smoothed_m.create(N, N, CV_32FC1);
  const float min_known =
      static_cast<float>(o.min_known_fraction * (2 * half + 1) * (2 * half + 1));
  const float tan2_max = static_cast<float>(std::tan(o.max_slope_rad) * std::tan(o.max_slope_rad));
  const float inv_cell2 = static_cast<float>(1.0 / (cell * cell));
  const float centre = 0.5f * static_cast<float>(N - 1);
  const auto zf = static_cast<float>(z_ref);
  out->slope_rad.create(N, N, CV_32FC1);
  out->roughness_m.create(N, N, CV_32FC1);
  out->plane_m.create(N, N, CV_32FC1);
  out->hazard.create(N, N, CV_8UC1);
  out->fringe_source.create(N, N, CV_8UC1);
  const float min_known_local =
      static_cast<float>(o.min_known_fraction * (2 * r_half + 1) * (2 * r_half + 1));
  while (out->window_moments.Next()) {
    const int r = out->window_moments.row();
    const float* m[detail::kPlaneMoments];
    const float* lm[detail::kPlaneMoments];
    for (int k = 0; k < detail::kPlaneMoments; ++k) {
      m[k] = out->window_moments.Sums(0, k);
      lm[k] = out->window_moments.Sums(1, k);
    }
    const float* zr = z.ptr<float>(r);
    const float* count = out->window_moments.Sums(2, 0);
    const float* sum = out->window_moments.Sums(2, 1);
    const float* limit = out->roughness_limit_m.ptr<float>(r);
    float* smooth = out->smoothed_m.ptr<float>(r);
    float* slope = out->slope_rad.ptr<float>(r);
    float* rough = out->roughness_m.ptr<float>(r);
    float* plane = out->plane_m.ptr<float>(r);
    std::uint8_t* hazard = out->hazard.ptr<std::uint8_t>(r);
    std::uint8_t* source = out->fringe_source.ptr<std::uint8_t>(r);
    const float y = static_cast<float>(r) - centre;
    for (int c = 0; c < N; ++c) {
      const bool known = std::isfinite(zr[c]);
      smooth[c] = known ? zf + sum[c] / count[c] : kUnknown;
      const float x = static_cast<float>(c) - centre;
      Plane wide, local;
      if (!known || lm[0][c] < min_known_local || !FitPlane(lm, c, x, y, &local)) {
        slope[c] = rough[c] = plane[c] = kUnknown;
        hazard[c] = 1;
        source[c] = 0;
        continue;
      }
      // The lander-wide plane's slope is the slope map (and eq. 2.5's A); where too little of
      // its window is known it is NaN, which costs 1 but is no hazard (the unknown cells are).
      slope[c] = kUnknown;
      if (m[0][c] >= min_known && FitPlane(m, c, x, y, &wide))
        slope[c] = Atan(std::sqrt((wide.gx * wide.gx + wide.gy * wide.gy) * inv_cell2));
      // The hazard is local: the 1 m plane too steep (a ramp, an object's side) or the cell
      // too far from it. A lander-wide plane tilted by a car 1 m away says that a lander
      // centred here would not fit, which D_min already says: as a hazard it would fatten
      // every obstacle by up to half a base before D_min added its own. The footprint check
      // fits the lander's disk before a site is returned.
      const float tan2 = (local.gx * local.gx + local.gy * local.gy) * inv_cell2;
      plane[c] = zf + local.at;
      const float above = smooth[c] - plane[c];
      rough[c] = std::abs(above);
      if (!(limit[c] >= 0)) {  // a NaN limit: too noisy to judge, a hazard
        hazard[c] = 1;
        source[c] = 0;
        continue;
      }
      const bool out_of_limits = tan2 > tan2_max || rough[c] > limit[c];
      // Out of limits below its own plane: perhaps only the fringe of something higher within
      // the plane's window (kFringe, decided below); out of limits on or above it: a hazard,
      // and the source of any fringe around it.
      hazard[c] = !out_of_limits ? 0 : (above < 0 ? kFringe : 1);
      source[c] = out_of_limits && above > 0 ? 1 : 0;
    }
  }
}

// A cell out of limits only because the plane through it is lifted or tilted by a higher
// hazard within the plane's window (bare ground beside a car) is that hazard's fringe, not a
// hazard: marking it would fatten every obstacle by up to half the roughness window before
// D_min added its own margin. Out-of-limits cells below their plane with no hazard standing
// above its plane within the window (a pit, a trench, a noise dip) stay hazards. The site's
// own disk is fitted and every cell of it checked before it is returned (slad.cpp), so a
// pit beside a car cannot pass there.
void ResolveFringeCells(int r_half, HazardMaps* out) {
  const int N = out->hazard.rows;
  detail::DilateSquare(out->fringe_source, r_half, &out->near_source, &out->row_any,
                       &out->column_counts);
  for (int r = 0; r < N; ++r) {
    std::uint8_t* hazard = out->hazard.ptr<std::uint8_t>(r);
    const std::uint8_t* near = out->near_source.ptr<std::uint8_t>(r);
    for (int c = 0; c < N; ++c)
      if (hazard[c] == kFringe) hazard[c] = near[c] ? 0 : 1;
  }
}

// Cost, eqs. 2.4–2.5, with the clearance term; then the 3×3 average.
void FillCostMaps(const HazardOptions& o, HazardMaps* out) {
  const int N = out->hazard.rows;
  out->d_min_m = 0.5 * o.lander_base_m + o.distance_margin_m;
  out->cost.create(N, N, CV_32FC1);
  const double w = o.clearance_weight, room = o.lander_base_m;
  for (int r = 0; r < N; ++r) {
    const float* slope = out->slope_rad.ptr<float>(r);
    const float* rough = out->roughness_m.ptr<float>(r);
    const float* dist = out->distance_m.ptr<float>(r);

    const std::uint8_t* hazard = out->hazard.ptr<std::uint8_t>(r);
    float* cost = out->cost.ptr<float>(r);
    for (int c = 0; c < N; ++c) {
      const double d = dist[c];
      if (hazard[c] || d < out->d_min_m) {
        cost[c] = 1.0f;  // eq. 2.4
        continue;
      }
      if (!std::isfinite(slope[c])) {
        cost[c] = 1.0f;  // no lander-wide plane to judge the slope by
        continue;
      }
      const double a = static_cast<double>(slope[c]) / o.max_slope_rad;  // eq. 2.5
      const double rr = static_cast<double>(rough[c]) / o.max_roughness_m;
      const double tight = std::max(0.0, 1.0 - (d - out->d_min_m) / room);
      cost[c] = static_cast<float>(std::min(1.0, a * rr + w * tight) / (1.0 + w));
    }
  }
  detail::Mean3x3(out->cost, &out->smoothed_cost);
}

}  // namespace

Status ComputeHazardMaps(const ElevationMap& map, const HazardOptions& o, const cv::Mat& limit_map,
                         HazardMaps* out) {
  PALACE_RETURN_IF_ERROR(ValidateHazardOptions(o));
  const int N = map.cells();
  if (N < 3 || map.elevation_m.type() != CV_32FC1 || map.elevation_m.cols != N || !(map.cell_m > 0))
    return HazardError("hazard maps: the elevation map is empty or not square");
  if (!limit_map.empty() &&
      (limit_map.size() != map.elevation_m.size() || limit_map.type() != CV_32FC1))
    return HazardError("hazard maps: the roughness limit map must be CV_32FC1 of the grid's size");
  const double cell = map.cell_m;
  FillSmallGaps(map.elevation_m, o.smoothing_cells / 2, out);
  const cv::Mat& z = out->filled_m;
  if (limit_map.empty()) {
    out->roughness_limit_m.create(N, N, CV_32FC1);
    out->roughness_limit_m.setTo(static_cast<float>(o.roughness_limit_m));
  } else {
    limit_map.copyTo(out->roughness_limit_m);
  }

  // Slope window: the lander's square (odd, in cells); roughness plane window: the smaller
  // roughness_window_m square; Z̄ window: smoothing_cells.
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * o.lander_base_m / cell)));
  const int r_half =
      std::clamp(static_cast<int>(std::lround(0.5 * o.roughness_window_m / cell)), 1, half);
  FitPlanesAndMarkHazards(z, ReferenceElevation(z), cell, o, half, r_half, out);
  ResolveFringeCells(r_half, out);
  // Distance to the nearest hazard, the map's outside counting as hazard (unseen = unsafe).
  detail::DistanceToHazard(out->hazard, cell, &out->distance_m, &out->distance_scratch);

  FillCostMaps(o, out);
  return Status::Ok();
}

}  // namespace palace::slad
