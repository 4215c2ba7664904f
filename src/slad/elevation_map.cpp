#include "palace/slad/elevation_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "palace/camera/ray.hpp"

namespace palace::slad {
namespace {

constexpr float kNoData = std::numeric_limits<float>::quiet_NaN();

Status ElevationError(const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, message);
}

// floor for |v| < kFar by truncation of a shifted value (no libm call on baseline x86-64);
// exact to 2^-11 of a cell. Grids have at most 2048 cells, so points beyond kFar cells are far
// off the grid and skipped.
constexpr float kFar = 4096;
inline int Floor(float v) {
  return static_cast<int>(v + kFar) - 4096;
}

bool Finite(const cv::Vec3f& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// One triangle of the range lattice rasterised onto the grid: every cell centre inside takes
// the linear interpolation of elevation, range and vertical cosine; the highest surface wins.
struct Vertex {
  double u, v;       // grid coordinates: column, row (cell centres at integers)
  double up, range;  // elevation, range (> 0); the vertical cosine is |up| / range
  double vc() const { return std::abs(up) / range; }
};

constexpr double kEdge = -1e-9;  // centres on a shared edge belong to both triangles

// The cell centre (col, r) into the map if triangle abc holds it (inv: 1 / its determinant).
inline void RasterCentre(const Vertex& a, const Vertex& b, const Vertex& c, double inv, int col,
                         int r, ElevationMap* m) {
  const double pu = col - a.u, pv = r - a.v;
  const double wb = (pu * (c.v - a.v) - (c.u - a.u) * pv) * inv;
  const double wc = ((b.u - a.u) * pv - pu * (b.v - a.v)) * inv;
  const double wa = 1.0 - wb - wc;
  if (wa < kEdge || wb < kEdge || wc < kEdge) return;
  const auto z = static_cast<float>(wa * a.up + wb * b.up + wc * c.up);
  float& up = m->elevation_m.ptr<float>(r)[col];
  if (!(z <= up)) {  // also replaces NaN (unset)
    up = z;
    m->range_m.ptr<float>(r)[col] = static_cast<float>(wa * a.range + wb * b.range + wc * c.range);
    m->vertical_cos.ptr<float>(r)[col] =
        static_cast<float>(wa * a.vc() + wb * b.vc() + wc * c.vc());
  }
}

inline double Det(const Vertex& a, const Vertex& b, const Vertex& c) {
  return (b.u - a.u) * (c.v - a.v) - (c.u - a.u) * (b.v - a.v);
}

void RasterTriangle(const Vertex& a, const Vertex& b, const Vertex& c, ElevationMap* m) {
  const int N = m->cells();
  const auto u0 = static_cast<float>(std::min(std::min(a.u, b.u), c.u));
  const auto u1 = static_cast<float>(std::max(std::max(a.u, b.u), c.u));
  const auto v0 = static_cast<float>(std::min(std::min(a.v, b.v), c.v));
  const auto v1 = static_cast<float>(std::max(std::max(a.v, b.v), c.v));
  const int c_begin = std::max(0, -Floor(-u0)), c_end = std::min(N - 1, Floor(u1));
  const int r_begin = std::max(0, -Floor(-v0)), r_end = std::min(N - 1, Floor(v1));
  if (c_begin > c_end || r_begin > r_end) return;  // covers no cell centre
  const double det = Det(a, b, c);
  if (std::abs(det) < 1e-12) return;
  const double inv = 1.0 / det;
  for (int r = r_begin; r <= r_end; ++r)
    for (int col = c_begin; col <= c_end; ++col)
      RasterCentre(a, b, c, inv, col, r, m);
}

// The block abdc's two triangles (abc, bdc) when the block's bounds hold one cell centre, the
// common case (blocks are mostly smaller than a cell): which triangle holds it, without either
// triangle's bounds and loops, which were most of the map's time.
void RasterBlockCentre(const Vertex& a, const Vertex& b, const Vertex& c, const Vertex& d, int col,
                       int r, ElevationMap* m) {
  const double det_abc = Det(a, b, c), det_bdc = Det(b, d, c);
  if (std::abs(det_abc) >= 1e-12) RasterCentre(a, b, c, 1.0 / det_abc, col, r, m);
  if (std::abs(det_bdc) >= 1e-12) RasterCentre(b, d, c, 1.0 / det_bdc, col, r, m);
}

}  // namespace

Eigen::Matrix3d ViewGeometry::RLevelFromRig() const {
  return RInertialFromBody(attitude) * RBodyFromCamera(camera_pitch_rad);
}

Status ValidateViewGeometry(const ViewGeometry& view) {
  const double half_pi = 0.5 * 3.14159265358979323846;
  auto check = [&](double a, const char* name, double limit) -> Status {
    if (!std::isfinite(a))
      return ElevationError(std::string("attitude: ") + name + " is not a finite number");
    if (std::abs(a) >= limit)
      return ElevationError(std::string("attitude: |") + name + "| must be below " +
                            std::to_string(static_cast<int>(std::lround(RadToDeg(limit)))) +
                            " deg, got " + std::to_string(RadToDeg(a)) + " deg");
    return Status::Ok();
  };
  PALACE_RETURN_IF_ERROR(check(view.attitude.roll_rad, "roll", half_pi));
  PALACE_RETURN_IF_ERROR(check(view.attitude.pitch_rad, "pitch", half_pi));
  PALACE_RETURN_IF_ERROR(check(view.attitude.yaw_rad, "yaw", 4 * half_pi + 1e-9));
  if (!std::isfinite(view.camera_pitch_rad) || std::abs(view.camera_pitch_rad) > half_pi + 1e-12)
    return ElevationError("camera pitch must be a finite angle in [-90, 90] deg");
  return Status::Ok();
}

Status ValidateElevationOptions(const ElevationOptions& o) {
  if (o.grid_cells < 16 || o.grid_cells > 2048)
    return ElevationError("grid size must be 16..2048 cells, got " + std::to_string(o.grid_cells));
  if (!(o.max_range_jump > 0 && o.max_range_jump < 1))
    return ElevationError("max range jump must be in (0, 1)");
  if (!(o.max_side_m > 0)) return ElevationError("max grid side must be > 0 m");
  if (!(o.max_range_factor >= 1)) return ElevationError("max range factor must be >= 1");
  if (!(o.pixel_angle_rad >= 0 && o.pixel_angle_rad < 0.1))
    return ElevationError("pixel angle must be in [0, 0.1) rad");
  return Status::Ok();
}

Eigen::Vector2d ElevationMap::CellCenter(int row, int col) const {
  return {north_max_m - (row + 0.5) * cell_m, east_min_m + (col + 0.5) * cell_m};
}

bool ElevationMap::CellAt(const Eigen::Vector2d& ne_m, int* row, int* col) const {
  const double r = (north_max_m - ne_m.x()) / cell_m, c = (ne_m.y() - east_min_m) / cell_m;
  if (!(r >= 0 && c >= 0 && r < cells() && c < cells())) return false;
  *row = static_cast<int>(r);
  *col = static_cast<int>(c);
  return true;
}

int ElevationMap::known_cells() const {
  int n = 0;
  for (int r = 0; r < elevation_m.rows; ++r) {
    const float* z = elevation_m.ptr<float>(r);
    for (int c = 0; c < elevation_m.cols; ++c)
      n += std::isfinite(z[c]) ? 1 : 0;
  }
  return n;
}

namespace {

// Horizontal bounds of the finite points within the range cap.
struct PointBounds {
  double n_lo = std::numeric_limits<double>::infinity(), n_hi = -n_lo, e_lo = n_lo, e_hi = -n_lo;
  int finite = 0;
};

// A speckle: a pixel whose range agrees (within the range jump, a factor) with none of its
// eight neighbours' — a single wrong disparity, or a surface one pixel wide, which stereo's
// matching window cannot measure. Blocks of full-resolution neighbours would be cut by the
// range-jump test anyway; this keeps such a pixel out of the thinned lattice, whose blocks span
// two pixels, and out of the grid's bounds, which a far outlier would stretch (coarser cells,
// and a small obstacle averaged away in them).
bool Speckle(const cv::Mat& ranges, int y, int x, float jump) {
  const float r = ranges.ptr<float>(y)[x];
  for (int dy = -1; dy <= 1; ++dy) {
    if (y + dy < 0 || y + dy >= ranges.rows) continue;
    const float* row = ranges.ptr<float>(y + dy);
    for (int dx = -1; dx <= 1; ++dx) {
      if ((dx == 0 && dy == 0) || x + dx < 0 || x + dx >= ranges.cols) continue;
      const float n = row[x + dx];
      if (n > 0 && std::max(n, r) <= std::min(n, r) * jump) return false;  // NaN: no
    }
  }
  return true;
}

PointBounds BoundsWithinCap(const cv::Mat& points, const cv::Mat& ranges, float range_cap,
                            float jump) {
  PointBounds bounds;
  for (int y = 0; y < points.rows; ++y) {
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(y);
    const float* r = ranges.ptr<float>(y);
    for (int x = 0; x < points.cols; ++x) {
      if (!Finite(p[x]) || !(r[x] <= range_cap)) continue;
      // Only a point that would widen the bounds is tested for a speckle (few are).
      const double n = p[x][0], e = p[x][1];
      const bool widens = n < bounds.n_lo || n > bounds.n_hi || e < bounds.e_lo || e > bounds.e_hi;
      if (widens && Speckle(ranges, y, x, jump)) continue;
      ++bounds.finite;
      bounds.n_lo = std::min(bounds.n_lo, static_cast<double>(p[x][0]));
      bounds.n_hi = std::max(bounds.n_hi, static_cast<double>(p[x][0]));
      bounds.e_lo = std::min(bounds.e_lo, static_cast<double>(p[x][1]));
      bounds.e_hi = std::max(bounds.e_hi, static_cast<double>(p[x][1]));
    }
  }
  return bounds;
}

// Grid coordinates of every stride-th point once (u = column, v = row, cell centres at
// integers) into out->uv_scratch.
// A speckle (above) gets no coordinates: it is no point of the lattice.
void GridCoordinates(const cv::Mat& points, const cv::Mat& ranges, int stride, float jump,
                     ElevationMap* out) {
  const double inv_cell = 1.0 / out->cell_m;
  out->uv_scratch.create(points.size(), CV_32FC2);
  for (int y = 0; y < points.rows; y += stride) {
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(y);
    cv::Vec2f* uv = out->uv_scratch.ptr<cv::Vec2f>(y);
    for (int x = 0; x < points.cols; x += stride) {
      const double north = p[x][0], east = p[x][1];
      uv[x] = Finite(p[x]) && !Speckle(ranges, y, x, jump)
                  ? cv::Vec2f(static_cast<float>((east - out->east_min_m) * inv_cell - 0.5),
                              static_cast<float>((out->north_max_m - north) * inv_cell - 0.5))
                  : cv::Vec2f(kNoData, kNoData);
    }
  }
}

// Each 2×2 block of lattice points (stride apart) as two triangles rasterised at the cell
// centres they cover; occlusion edges (a range jump) and points beyond the cap are no surface.
// Most blocks are smaller than a cell and cover no cell centre, which the block's bounds tell
// before any triangle is set up.
void RasterLattice(const cv::Mat& points, const cv::Mat& ranges, int stride, float range_cap,
                   double max_range_jump, ElevationMap* out) {
  const int N = out->elevation_m.rows;
  const double jump = 1.0 + max_range_jump;
  auto vertex = [&](const cv::Vec3f& p, const cv::Vec2f& uv, float range) {
    return Vertex{uv[0], uv[1], -double{p[2]}, std::max(1e-9, double{range})};
  };
  for (int y = 0; y + stride < points.rows; y += stride) {
    const cv::Vec3f* p0 = points.ptr<cv::Vec3f>(y);
    const cv::Vec3f* p1 = points.ptr<cv::Vec3f>(y + stride);
    const cv::Vec2f* q0 = out->uv_scratch.ptr<cv::Vec2f>(y);
    const cv::Vec2f* q1 = out->uv_scratch.ptr<cv::Vec2f>(y + stride);
    const float* r0 = ranges.ptr<float>(y);
    const float* r1 = ranges.ptr<float>(y + stride);
    for (int x = 0; x + stride < points.cols; x += stride) {
      const float u_lo =
          std::min(std::min(q0[x][0], q0[x + stride][0]), std::min(q1[x][0], q1[x + stride][0]));
      const float u_hi =
          std::max(std::max(q0[x][0], q0[x + stride][0]), std::max(q1[x][0], q1[x + stride][0]));
      const float v_lo =
          std::min(std::min(q0[x][1], q0[x + stride][1]), std::min(q1[x][1], q1[x + stride][1]));
      const float v_hi =
          std::max(std::max(q0[x][1], q0[x + stride][1]), std::max(q1[x][1], q1[x + stride][1]));
      // A missing point's uv is NaN, which std::min and std::max may drop: test each.
      if (std::isnan(q0[x][0]) || std::isnan(q0[x + stride][0]) || std::isnan(q1[x][0]) ||
          std::isnan(q1[x + stride][0]))
        continue;
      // Does [lo, hi] hold a whole number (a cell centre)?
      if (!(u_lo > -kFar && u_hi < kFar && v_lo > -kFar && v_hi < kFar)) continue;
      const int col_lo = -Floor(-u_lo), col_hi = Floor(u_hi);
      const int row_lo = -Floor(-v_lo), row_hi = Floor(v_hi);
      if (col_hi < col_lo || row_hi < row_lo) continue;
      const float lo = std::min(std::min(r0[x], r0[x + stride]), std::min(r1[x], r1[x + stride]));
      const float hi = std::max(std::max(r0[x], r0[x + stride]), std::max(r1[x], r1[x + stride]));
      if (!(lo > 0) || double{hi} > double{lo} * jump) continue;  // occlusion edge: not a surface
      if (hi > range_cap) continue;
      const Vertex a = vertex(p0[x], q0[x], r0[x]),
                   b = vertex(p0[x + stride], q0[x + stride], r0[x + stride]);
      const Vertex c = vertex(p1[x], q1[x], r1[x]),
                   d = vertex(p1[x + stride], q1[x + stride], r1[x + stride]);
      if (col_lo == col_hi && row_lo == row_hi) {
        if (col_lo >= 0 && col_lo < N && row_lo >= 0 && row_lo < N)
          RasterBlockCentre(a, b, c, d, col_lo, row_lo, out);
        continue;
      }
      RasterTriangle(a, b, c, out);
      RasterTriangle(b, d, c, out);
    }
  }
}

}  // namespace

Status BuildElevationMap(const cv::Mat& points, const cv::Mat& ranges,
                         const ElevationOptions& options, ElevationMap* out) {
  PALACE_RETURN_IF_ERROR(ValidateElevationOptions(options));
  if (points.empty() || points.type() != CV_32FC3)
    return ElevationError("elevation map: the points must be a non-empty CV_32FC3 image");
  if (ranges.size() != points.size() || ranges.type() != CV_32FC1)
    return ElevationError("elevation map: the ranges must be CV_32FC1 of the points' size");
  const int N = options.grid_cells;
  // The grid covers the points out to max_range_factor × their median range: a few far points
  // at a grazing angle (the horizon side of an oblique view) must not stretch it.
  std::vector<float>& sample = out->range_sample;
  sample.clear();
  for (int y = 0; y < points.rows; y += 4) {
    const float* r = ranges.ptr<float>(y);
    for (int x = 0; x < points.cols; x += 4)
      if (std::isfinite(r[x]) && r[x] > 0) sample.push_back(r[x]);
  }
  if (sample.empty()) return MakeError(ErrorCode::kNotFound, "elevation map: no range data");
  std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2),
                   sample.end());
  const float range_cap =
      static_cast<float>(options.max_range_factor * double{sample[sample.size() / 2]});
  const auto jump = static_cast<float>(1.0 + options.max_range_jump);
  const PointBounds bounds = BoundsWithinCap(points, ranges, range_cap, jump);
  if (bounds.finite < 3) return MakeError(ErrorCode::kNotFound, "elevation map: no range data");
  double side = std::max(bounds.n_hi - bounds.n_lo, bounds.e_hi - bounds.e_lo);
  if (!(side > 1e-6))
    return MakeError(ErrorCode::kNotFound, "elevation map: the points span no area");
  side = std::min(side, options.max_side_m) * (1.0 + 1e-6);
  out->cell_m = side / N;
  // Lattice stride: every s-th pixel, while s neighbours stay within a cell of each other on the
  // ground at the median range (the grid holds nothing finer) and s ≤ 2 (stereo's 5-pixel
  // matching window already smooths disparity at that scale, so sampling it every second pixel
  // loses nothing it measured).
  int stride = 1;
  if (options.pixel_angle_rad > 0) {
    const double footprint = double{sample[sample.size() / 2]} * options.pixel_angle_rad;
    stride = std::clamp(static_cast<int>(out->cell_m / footprint), 1, 2);
  }
  out->lattice_stride = stride;
  out->north_max_m = 0.5 * (bounds.n_lo + bounds.n_hi) + 0.5 * side;
  out->east_min_m = 0.5 * (bounds.e_lo + bounds.e_hi) - 0.5 * side;
  // Filled row by row: cv::Mat::setTo puts its scalar on the heap at every call.
  for (cv::Mat* m : {&out->elevation_m, &out->range_m, &out->vertical_cos}) {
    m->create(N, N, CV_32FC1);
    for (int r = 0; r < N; ++r)
      std::fill_n(m->ptr<float>(r), N, kNoData);
  }

  GridCoordinates(points, ranges, stride, jump, out);
  RasterLattice(points, ranges, stride, range_cap, options.max_range_jump, out);
  return Status::Ok();
}

Status UnitRays(const camera::CahvorModel& model, cv::Mat* rays_rig) {
  const int W = model.size().width_px, H = model.size().height_px;
  if (W <= 0 || H <= 0) return ElevationError("camera model: image size unknown");
  rays_rig->create(H, W, CV_32FC3);
  for (int y = 0; y < H; ++y) {
    cv::Vec3f* d = rays_rig->ptr<cv::Vec3f>(y);
    for (int x = 0; x < W; ++x) {
      camera::Ray ray;
      if (!model.Unproject(Eigen::Vector2d(x, y), &ray)) {
        d[x] = cv::Vec3f(kNoData, kNoData, kNoData);
        continue;
      }
      d[x] = cv::Vec3f(static_cast<float>(ray.direction.x()), static_cast<float>(ray.direction.y()),
                       static_cast<float>(ray.direction.z()));
    }
  }
  return Status::Ok();
}

Status PointsFromRangeImage(const cv::Mat& range_m, const cv::Mat& rays_rig,
                            const ViewGeometry& view, cv::Mat* points_level) {
  PALACE_RETURN_IF_ERROR(ValidateViewGeometry(view));
  if (range_m.empty()) return ElevationError("range map: empty image");
  if (range_m.type() != CV_32FC1)
    return ElevationError("range map: must be one float channel (PFM)");
  if (range_m.size() != rays_rig.size())
    return ElevationError("range map: " + std::to_string(range_m.cols) + "x" +
                          std::to_string(range_m.rows) + " but the camera model is " +
                          std::to_string(rays_rig.cols) + "x" + std::to_string(rays_rig.rows));
  const Eigen::Matrix3f R = view.RLevelFromRig().cast<float>();
  points_level->create(range_m.size(), CV_32FC3);
  for (int y = 0; y < range_m.rows; ++y) {
    const float* r = range_m.ptr<float>(y);
    const cv::Vec3f* d = rays_rig.ptr<cv::Vec3f>(y);
    cv::Vec3f* p = points_level->ptr<cv::Vec3f>(y);
    for (int x = 0; x < range_m.cols; ++x) {
      if (!(std::isfinite(r[x]) && r[x] > 0) || !Finite(d[x])) {
        p[x] = cv::Vec3f(kNoData, kNoData, kNoData);
        continue;
      }
      const Eigen::Vector3f q = r[x] * (R * Eigen::Vector3f(d[x][0], d[x][1], d[x][2]));
      p[x] = cv::Vec3f(q.x(), q.y(), q.z());
    }
  }
  return Status::Ok();
}

Status PointsFromRigPoints(const cv::Mat& points_rig, const Eigen::Vector3d& camera_center_rig,
                           const ViewGeometry& view, cv::Mat* points_level, cv::Mat* ranges) {
  PALACE_RETURN_IF_ERROR(ValidateViewGeometry(view));
  if (points_rig.empty() || points_rig.type() != CV_32FC3)
    return ElevationError("points: must be a non-empty CV_32FC3 image");
  const Eigen::Matrix3f R = view.RLevelFromRig().cast<float>();
  const Eigen::Vector3f C = camera_center_rig.cast<float>();
  points_level->create(points_rig.size(), CV_32FC3);
  ranges->create(points_rig.size(), CV_32FC1);
  for (int y = 0; y < points_rig.rows; ++y) {
    const cv::Vec3f* in = points_rig.ptr<cv::Vec3f>(y);
    cv::Vec3f* p = points_level->ptr<cv::Vec3f>(y);
    float* r = ranges->ptr<float>(y);
    for (int x = 0; x < points_rig.cols; ++x) {
      if (!Finite(in[x])) {
        p[x] = cv::Vec3f(kNoData, kNoData, kNoData);
        r[x] = kNoData;
        continue;
      }
      const Eigen::Vector3f q = R * (Eigen::Vector3f(in[x][0], in[x][1], in[x][2]) - C);
      p[x] = cv::Vec3f(q.x(), q.y(), q.z());
      r[x] = q.norm();
    }
  }
  return Status::Ok();
}

}  // namespace palace::slad
