#include "palace/sim/landing_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "format_number.hpp"
#include "palace/sim/object_ids.hpp"
#include "scene_mesh.hpp"

namespace palace::sim {
namespace {

using internal::FormatNumber;

Status Fail(const std::string& what) {
  return Error{ErrorCode::kInvalidArgument, "landing truth: " + what};
}

Status ValidateInputs(const World& world, const LanderSpec& lander, const TruthGrid& grid) {
  if (!(lander.base_m >= 0.5 && lander.base_m <= 20.0))
    return Fail("lander base must be in [0.5, 20] m, got " + FormatNumber(lander.base_m));
  if (!(lander.max_slope_rad > 0 && lander.max_slope_rad < DegToRad(60)))
    return Fail("max slope must be in (0, 60) deg, got " +
                FormatNumber(RadToDeg(lander.max_slope_rad)));
  if (!(lander.max_roughness_m > 0 && std::isfinite(lander.max_roughness_m)))
    return Fail("max roughness must be > 0, got " + FormatNumber(lander.max_roughness_m));
  if (!(grid.cell_m >= 0.01 && grid.cell_m <= 1.0))
    return Fail("grid cell must be in [0.01, 1] m, got " + FormatNumber(grid.cell_m));
  if (!(grid.size_m >= grid.cell_m && grid.cells() <= 4096))
    return Fail("grid size " + FormatNumber(grid.size_m) + " m must hold 1 to 4096 cells a side");
  if (!grid.center_ne_m.allFinite()) return Fail("grid centre must be finite");
  const Eigen::Vector2d half = 0.5 * world.ground.size_m;
  if ((grid.center_ne_m.cwiseAbs().array() + 0.5 * grid.size_m > half.array() + 1e-9).any())
    return Fail("the grid (" + FormatNumber(grid.size_m) + " m square at " +
                FormatNumber(grid.center_ne_m.x()) + ", " + FormatNumber(grid.center_ne_m.y()) +
                ") extends past the world's ground");
  return Status::Ok();
}

// Highest raised surface over every cell centre of a padded grid: triangles of raised objects
// rasterised from above (vertical faces have no area there and are skipped).
cv::Mat RasteriseHeights(const World& world, const TruthGrid& grid, int pad) {
  const int n = grid.cells() + 2 * pad;
  cv::Mat h(n, n, CV_32FC1, cv::Scalar(0));
  const double north0 = grid.center_ne_m.x() + 0.5 * grid.size_m + pad * grid.cell_m;
  const double east0 = grid.center_ne_m.y() - 0.5 * grid.size_m - pad * grid.cell_m;
  const std::vector<internal::Vertex> mesh = internal::BuildSceneMesh(world);
  for (std::size_t i = 0; i + 2 < mesh.size(); i += 3) {
    const int id = static_cast<int>(std::lround(mesh[i].object_id));
    if (!IsRaised(DescribeObject(world, id).kind)) continue;
    // Triangle in (column, row) coordinates of cell centres, height = −D.
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      const auto& v = mesh[i + static_cast<std::size_t>(k)];
      p[k] = Eigen::Vector2d((static_cast<double>(v.position[1]) - east0) / grid.cell_m - 0.5,
                             (north0 - static_cast<double>(v.position[0])) / grid.cell_m - 0.5);
      z[k] = -static_cast<double>(v.position[2]);
    }
    const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double area = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(area) < 1e-9) continue;  // vertical face
    const int c0 =
        std::max(0, static_cast<int>(std::ceil(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int c1 =
        std::min(n - 1, static_cast<int>(std::floor(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int r0 =
        std::max(0, static_cast<int>(std::ceil(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int r1 =
        std::min(n - 1, static_cast<int>(std::floor(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int r = r0; r <= r1; ++r) {
      float* row = h.ptr<float>(r);
      for (int c = c0; c <= c1; ++c) {
        const Eigen::Vector2d d = Eigen::Vector2d(c, r) - p[0];
        const double u = (d.x() * e2.y() - d.y() * e2.x()) / area;
        const double v = (e1.x() * d.y() - e1.y() * d.x()) / area;
        if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
        const float height = static_cast<float>(z[0] + u * (z[1] - z[0]) + v * (z[2] - z[0]));
        row[c] = std::max(row[c], height);
      }
    }
  }
  return h;
}

}  // namespace

int TruthGrid::cells() const {
  return static_cast<int>(std::lround(size_m / cell_m));
}

Eigen::Vector2d LandingTruth::CellCenter(int row, int col) const {
  return Eigen::Vector2d(grid.center_ne_m.x() + 0.5 * grid.size_m - (row + 0.5) * grid.cell_m,
                         grid.center_ne_m.y() - 0.5 * grid.size_m + (col + 0.5) * grid.cell_m);
}

bool LandingTruth::CellAt(const Eigen::Vector2d& ne_m, int* row, int* col) const {
  const double r = (grid.center_ne_m.x() + 0.5 * grid.size_m - ne_m.x()) / grid.cell_m;
  const double c = (ne_m.y() - grid.center_ne_m.y() + 0.5 * grid.size_m) / grid.cell_m;
  if (!(r >= 0 && c >= 0 && r < safe.rows && c < safe.cols)) return false;
  *row = static_cast<int>(r);
  *col = static_cast<int>(c);
  return true;
}

int LandingTruth::safe_cells() const {
  return cv::countNonZero(safe);
}

double LandingTruth::best_clearance_m() const {
  double best = 0;
  for (int r = 0; r < safe.rows; ++r)
    for (int c = 0; c < safe.cols; ++c)
      if (safe.at<unsigned char>(r, c))
        best = std::max(best, static_cast<double>(distance_to_hazard_m.at<float>(r, c)));
  return best;
}

Expected<LandingTruth> ComputeLandingTruth(const World& world, const LanderSpec& lander,
                                           const TruthGrid& grid) {
  PALACE_RETURN_IF_ERROR(ValidateInputs(world, lander, grid));
  const int n = grid.cells();
  const int radius = static_cast<int>(std::floor(0.5 * lander.base_m / grid.cell_m));
  const cv::Mat padded = RasteriseHeights(world, grid, radius);

  // The footprint disk and its first moments: for a symmetric disk the least-squares plane
  // h ≈ c0 + a·dx + b·dy decouples into c0 = Σh/N, a = Σ dx·h / Σdx², b = Σ dy·h / Σdy².
  const int k = 2 * radius + 1;
  cv::Mat disk(k, k, CV_32FC1, cv::Scalar(0)), kx = disk.clone(), ky = disk.clone();
  std::vector<cv::Point> offsets;
  double count = 0, sxx = 0;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if (dx * dx + dy * dy > radius * radius) continue;
      disk.at<float>(dy + radius, dx + radius) = 1;
      kx.at<float>(dy + radius, dx + radius) = static_cast<float>(dx);
      ky.at<float>(dy + radius, dx + radius) = static_cast<float>(dy);
      offsets.emplace_back(dx, dy);
      count += 1;
      sxx += dx * dx;
    }
  }
  cv::Mat sum_h, sum_xh, sum_yh, h64;
  padded.convertTo(h64, CV_64FC1);
  cv::Mat disk64, kx64, ky64;
  disk.convertTo(disk64, CV_64FC1);
  kx.convertTo(kx64, CV_64FC1);
  ky.convertTo(ky64, CV_64FC1);
  cv::filter2D(h64, sum_h, CV_64F, disk64, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::filter2D(h64, sum_xh, CV_64F, kx64, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::filter2D(h64, sum_yh, CV_64F, ky64, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  // Footprints that contain nothing raised are flat ground: slope and roughness 0.
  cv::Mat raised = padded > 0, near_raised;
  cv::Mat disk_u8;
  disk.convertTo(disk_u8, CV_8UC1);
  cv::dilate(raised, near_raised, disk_u8);

  LandingTruth t;
  t.grid = grid;
  t.lander = lander;
  t.height_m = padded(cv::Rect(radius, radius, n, n)).clone();
  t.slope_rad = cv::Mat(n, n, CV_32FC1, cv::Scalar(0));
  t.roughness_m = cv::Mat(n, n, CV_32FC1, cv::Scalar(0));
  t.safe = cv::Mat(n, n, CV_8UC1, cv::Scalar(1));
  const double r_max = lander.max_roughness_m;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const int pr = r + radius, pc = c + radius;
      if (!near_raised.at<unsigned char>(pr, pc)) continue;
      const double c0 = sum_h.at<double>(pr, pc) / count;
      const double a = sum_xh.at<double>(pr, pc) / sxx;  // per cell eastwards
      const double b = sum_yh.at<double>(pr, pc) / sxx;  // per cell southwards (rows)
      const double slope = std::atan(std::hypot(a, b) / grid.cell_m);
      double worst = 0;
      for (const cv::Point& o : offsets) {
        const double dev = std::abs(static_cast<double>(padded.at<float>(pr + o.y, pc + o.x)) -
                                    (c0 + a * o.x + b * o.y));
        if (dev > worst) {
          worst = dev;
          if (worst > r_max) break;  // out of limits: the exact excess does not matter
        }
      }
      t.slope_rad.at<float>(r, c) = static_cast<float>(slope);
      t.roughness_m.at<float>(r, c) = static_cast<float>(worst);
      if (slope > lander.max_slope_rad || worst > r_max) t.safe.at<unsigned char>(r, c) = 0;
    }
  }
  if (cv::countNonZero(t.safe) == n * n) {
    t.distance_to_hazard_m =
        cv::Mat(n, n, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  } else {
    cv::distanceTransform(t.safe, t.distance_to_hazard_m, cv::DIST_L2, cv::DIST_MASK_PRECISE,
                          CV_32F);
    t.distance_to_hazard_m *= grid.cell_m;
  }
  return t;
}

Expected<TruthGrid> GridCoveringPoints(const cv::Mat& point_ned, double cell_m, double margin_m,
                                       double max_size_m) {
  double n0 = std::numeric_limits<double>::infinity(), n1 = -n0, e0 = n0, e1 = -n0;
  for (int y = 0; y < point_ned.rows; ++y) {
    for (int x = 0; x < point_ned.cols; ++x) {
      const cv::Vec3f p = point_ned.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[0])) continue;
      n0 = std::min(n0, static_cast<double>(p[0]));
      n1 = std::max(n1, static_cast<double>(p[0]));
      e0 = std::min(e0, static_cast<double>(p[1]));
      e1 = std::max(e1, static_cast<double>(p[1]));
    }
  }
  if (!std::isfinite(n0))
    return MakeError(ErrorCode::kInvalidArgument, "the view shows no ground: no truth grid");
  TruthGrid grid;
  grid.cell_m = cell_m;
  grid.center_ne_m = Eigen::Vector2d(0.5 * (n0 + n1), 0.5 * (e0 + e1));
  const double side = std::max(n1 - n0, e1 - e0) + 2 * margin_m;
  grid.size_m = std::min(max_size_m, std::ceil(side / cell_m) * cell_m);
  return grid;
}

ImageLandingTruth LandingTruthInImage(const LandingTruth& truth, const cv::Mat& point_ned) {
  ImageLandingTruth out;
  out.safe_u8 = cv::Mat(point_ned.size(), CV_8UC1, cv::Scalar(128));
  out.distance_to_hazard_m =
      cv::Mat(point_ned.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < point_ned.rows; ++y) {
    for (int x = 0; x < point_ned.cols; ++x) {
      const cv::Vec3f p = point_ned.at<cv::Vec3f>(y, x);
      int r = 0, c = 0;
      if (!std::isfinite(p[0]) || !truth.CellAt(Eigen::Vector2d(p[0], p[1]), &r, &c)) continue;
      out.safe_u8.at<unsigned char>(y, x) = truth.safe.at<unsigned char>(r, c) ? 255 : 0;
      out.distance_to_hazard_m.at<float>(y, x) = truth.distance_to_hazard_m.at<float>(r, c);
    }
  }
  return out;
}

}  // namespace palace::sim
