// Dot-grid detection: blob candidates, grid assembly, sub-pixel centroids.
//
// 1. Candidates: the image is binarised by local-mean thresholds at several block sizes (so
//    that dots of any size are segmented whole by at least one of them); connected
//    components that have a plausible area, do not touch the image border and are filled
//    ellipses (area consistent with their second moments) are kept, duplicates across block
//    sizes merged.
// 2. Grid: from a seed candidate and its two nearest non-parallel neighbours a lattice is
//    grown cell by cell, each new cell predicted by a homography (or, with few cells, an
//    affine map) fitted to the assigned cells around it. Local fits follow perspective and
//    mild lens distortion, which a global model would not. The grown lattice must be exactly
//    COLSxROWS (in some lattice basis).
// 3. Centroids: each dot's centre is the centroid of (local background - intensity) over an
//    elliptical window a few pixels larger than the dot, the background being a plane fitted
//    to a ring around the window. Blur does not move a centroid, and the background plane
//    removes illumination gradients, so what remains is noise (about 0.01 px for 8-12 px
//    dots at 2 grey levels of noise); the window is re-centred on the estimate and the
//    centroid recomputed until it settles. The centroid is that of the dot's image, which
//    under perspective is not the image of the dot's centre: that bias is left to the
//    calibration, which knows the camera model.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "board_detector_internal.hpp"

namespace palace::calib::internal {

namespace {

// Smallest blob kept as a dot candidate, pixels (a disc of about 3.6 px diameter). Smaller
// dots cannot be measured to a useful accuracy anyway.
constexpr double kMinBlobArea = 10.0;
// Filled-ellipse test: a component's area over the area of the ellipse with the same second
// moments. 1 for a filled ellipse at any tilt; rings, crescents and merged blobs fall well
// below, while pixelisation of small discs stays within a few percent. (Squares pass too:
// the grid assembly is what rejects other dark shapes.)
constexpr double kMinFill = 0.8;
constexpr double kMaxFill = 1.2;
// Minor/major axis ratio: 0.2 allows views up to about 78 degrees off the board's normal.
constexpr double kMinAxisRatio = 0.2;
// Neighbouring dots have similar image areas even under strong perspective.
constexpr double kMaxNeighbourAreaRatio = 2.5;
// A predicted lattice cell accepts the nearest candidate within this fraction of the
// smallest local lattice step.
constexpr double kCellTolerance = 0.3;
// Largest entry of the changes of lattice basis tried to make a grown lattice rectangular:
// a seed's nearest neighbours may be diagonal steps under strong foreshortening.
constexpr int kMaxBasisEntry = 3;
// Growth passes over the lattice's border cells.
constexpr int kMaxGrowthPasses = 3;
// Centroid window: margin beyond the thresholded dot (covers blur and threshold offset) and
// the width of the background ring beyond the window, pixels.
constexpr double kWindowMargin = 2.5;
constexpr double kMaxRingWidth = 3.0;
constexpr double kMinRingWidth = 1.0;
// Room kept free between a window's ring and the blurred edge of a neighbouring dot, pixels.
constexpr double kNeighbourClearance = 1.5;
constexpr int kMaxCentroidIterations = 5;
constexpr double kCentroidConvergencePx = 1e-3;

using Cell = std::pair<int, int>;  // lattice coordinates (i, j)

struct Blob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // pixel centres at integer coordinates
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();     // second central moments of the area
  double area = 0.0;                                 // pixels
  double fill = 0.0;                                 // see kMinFill

  double EquivalentDiameter() const { return 2.0 * std::sqrt(area / std::numbers::pi); }
};

struct MomentSums {
  int origin_x = 0;
  int origin_y = 0;
  double n = 0.0;
  double sx = 0.0;
  double sy = 0.0;
  double sxx = 0.0;
  double sxy = 0.0;
  double syy = 0.0;
};

// Eigenvalues (descending) of a symmetric 2x2 matrix.
std::pair<double, double> SymmetricEigenvalues(const Eigen::Matrix2d& m) {
  const double half_trace = 0.5 * (m(0, 0) + m(1, 1));
  const double half_diff = 0.5 * (m(0, 0) - m(1, 1));
  const double root = std::sqrt(half_diff * half_diff + m(0, 1) * m(1, 0));
  return {half_trace + root, half_trace - root};
}

// Connected components of a binary image that pass the dot gates, appended to `out`.
void ExtractBlobs(const cv::Mat& binary, double max_area, std::vector<Blob>& out) {
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  std::vector<int> slot(static_cast<std::size_t>(std::max(count, 0)), -1);
  std::vector<MomentSums> sums;
  for (int label = 1; label < count; ++label) {
    const int* s = stats.ptr<int>(label);
    const double area = s[cv::CC_STAT_AREA];
    if (area < kMinBlobArea || area > max_area) continue;
    const int left = s[cv::CC_STAT_LEFT];
    const int top = s[cv::CC_STAT_TOP];
    // A component touching the border may be a dot cut by it: its centroid would be wrong.
    if (left == 0 || top == 0 || left + s[cv::CC_STAT_WIDTH] >= binary.cols ||
        top + s[cv::CC_STAT_HEIGHT] >= binary.rows) {
      continue;
    }
    slot[static_cast<std::size_t>(label)] = static_cast<int>(sums.size());
    MomentSums m;
    m.origin_x = left;
    m.origin_y = top;
    sums.push_back(m);
  }
  if (sums.empty()) return;

  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const int label = row[x];
      if (label <= 0) continue;
      const int index = slot[static_cast<std::size_t>(label)];
      if (index < 0) continue;
      MomentSums& m = sums[static_cast<std::size_t>(index)];
      // Sums relative to the bounding box keep the second moments free of cancellation.
      const double dx = x - m.origin_x;
      const double dy = y - m.origin_y;
      m.n += 1.0;
      m.sx += dx;
      m.sy += dy;
      m.sxx += dx * dx;
      m.sxy += dx * dy;
      m.syy += dy * dy;
    }
  }

  for (const MomentSums& m : sums) {
    Blob blob;
    blob.area = m.n;
    const double mx = m.sx / m.n;
    const double my = m.sy / m.n;
    blob.centre = Eigen::Vector2d(m.origin_x + mx, m.origin_y + my);
    // Each pixel is a unit square, not a point: its own variance 1/12 per axis makes the
    // moments those of the covered area.
    blob.cov(0, 0) = m.sxx / m.n - mx * mx + 1.0 / 12.0;
    blob.cov(1, 1) = m.syy / m.n - my * my + 1.0 / 12.0;
    blob.cov(0, 1) = blob.cov(1, 0) = m.sxy / m.n - mx * my;
    const auto [major, minor] = SymmetricEigenvalues(blob.cov);
    if (!(minor > 0.0) || minor < kMinAxisRatio * kMinAxisRatio * major) continue;
    // A filled ellipse with semi-axes a, b has moments a^2/4, b^2/4 and area pi a b.
    blob.fill = blob.area / (4.0 * std::numbers::pi * std::sqrt(major * minor));
    if (blob.fill < kMinFill || blob.fill > kMaxFill) continue;
    out.push_back(blob);
  }
}

// The grey level at a given fraction of the image histogram.
double Percentile(const cv::Mat& image_u8, double fraction) {
  std::array<double, 256> histogram{};
  for (int y = 0; y < image_u8.rows; ++y) {
    const std::uint8_t* row = image_u8.ptr<std::uint8_t>(y);
    for (int x = 0; x < image_u8.cols; ++x)
      histogram[row[x]] += 1.0;
  }
  const double target = fraction * static_cast<double>(image_u8.total());
  double cumulative = 0.0;
  for (int level = 0; level < 256; ++level) {
    cumulative += histogram[static_cast<std::size_t>(level)];
    if (cumulative >= target) return level;
  }
  return 255.0;
}

// Dark-blob candidates of an image in which the dots are dark.
std::vector<Blob> FindCandidates(const cv::Mat& dark_dots, const BoardSpec& spec) {
  const int min_dim = std::min(dark_dots.cols, dark_dots.rows);
  // The offset below the local mean that makes a pixel "dark": a fraction of the image's
  // contrast, but well above sensor noise.
  const double contrast = Percentile(dark_dots, 0.98) - Percentile(dark_dots, 0.02);
  const double offset = std::clamp(0.12 * contrast, 4.0, 40.0);
  // A dot is segmented whole when the block is a few times its diameter; a range of blocks
  // covers dots from a few pixels to a large fraction of the image.
  std::vector<int> blocks;
  for (const double divisor : {40.0, 20.0, 10.0, 5.0, 2.5}) {
    int block = std::max(7, static_cast<int>(min_dim / divisor));
    if (block % 2 == 0) ++block;
    if (std::find(blocks.begin(), blocks.end(), block) == blocks.end()) blocks.push_back(block);
  }
  // A dot is at most a grid cell's worth of the image.
  const double cells = std::max(1, (spec.cols - 1) * (spec.rows - 1));
  const double max_area = static_cast<double>(dark_dots.total()) / cells;

  std::vector<Blob> all;
  cv::Mat binary;
  for (const int block : blocks) {
    cv::adaptiveThreshold(dark_dots, binary, 255.0, cv::ADAPTIVE_THRESH_MEAN_C,
                          cv::THRESH_BINARY_INV, block, offset);
    ExtractBlobs(binary, max_area, all);
  }

  // The same dot is found at several block sizes: keep one, preferring a well-filled blob and
  // among those the largest (the most complete segmentation).
  const auto good = [](const Blob& b) { return std::abs(b.fill - 1.0) < 0.1; };
  std::sort(all.begin(), all.end(), [&good](const Blob& l, const Blob& r) {
    if (good(l) != good(r)) return good(l);
    if (good(l)) return l.area > r.area;
    return std::abs(l.fill - 1.0) < std::abs(r.fill - 1.0);
  });
  std::vector<Blob> kept;
  for (const Blob& blob : all) {
    const double radius = 0.5 * blob.EquivalentDiameter();
    const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const Blob& k) {
      return (k.centre - blob.centre).norm() < std::max(radius, 0.5 * k.EquivalentDiameter());
    });
    if (!duplicate) kept.push_back(blob);
  }
  return kept;
}

// Radius queries over the candidates, via a sort on x.
class PointIndex {
 public:
  explicit PointIndex(const std::vector<Blob>& blobs) : m_blobs(blobs) {
    m_by_x.reserve(blobs.size());
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      m_by_x.emplace_back(blobs[i].centre.x(), static_cast<int>(i));
    }
    std::sort(m_by_x.begin(), m_by_x.end());
  }

  // Indices of the candidates within `radius` of `q`, nearest first.
  std::vector<int> Within(const Eigen::Vector2d& q, double radius) const {
    std::vector<std::pair<double, int>> found;
    auto it = std::lower_bound(m_by_x.begin(), m_by_x.end(),
                               std::make_pair(q.x() - radius, std::numeric_limits<int>::min()));
    for (; it != m_by_x.end() && it->first <= q.x() + radius; ++it) {
      const double d = (m_blobs[static_cast<std::size_t>(it->second)].centre - q).norm();
      if (d <= radius) found.emplace_back(d, it->second);
    }
    std::sort(found.begin(), found.end());
    std::vector<int> indices;
    indices.reserve(found.size());
    for (const auto& [d, index] : found)
      indices.push_back(index);
    return indices;
  }

 private:
  const std::vector<Blob>& m_blobs;
  std::vector<std::pair<double, int>> m_by_x;
};

bool AreasSimilar(double a, double b) {
  return a < kMaxNeighbourAreaRatio * b && b < kMaxNeighbourAreaRatio * a;
}

// A local map from lattice coordinates, relative to a target cell, to pixels: its prediction
// for the target and its linearisation there.
struct LocalMap {
  Eigen::Matrix2d linear;
  Eigen::Vector2d at_target;  // the predicted position of the target cell
  double mean_area = 0.0;     // of the cells it was fitted to

  // The shortest lattice step near the target, pixels: the scale for matching tolerances.
  double MinStep() const {
    const Eigen::Vector2d a = linear.col(0);
    const Eigen::Vector2d b = linear.col(1);
    return std::min({a.norm(), b.norm(), (a + b).norm(), (a - b).norm()});
  }
};

struct LatticeSample {
  Eigen::Vector2d cell;    // lattice offset from the target
  Eigen::Vector2d centre;  // pixels
  double weight = 0.0;
};

// Weighted homography from lattice offsets to pixels (DLT, pixels normalised about the affine
// prediction), evaluated at the target. Extrapolating one cell, it follows perspective
// foreshortening that an affine map misses at strong tilt.
std::optional<LocalMap> FitLocalHomography(const std::vector<LatticeSample>& samples,
                                           const LocalMap& affine) {
  const double scale = affine.MinStep();
  if (!(scale > 0.0)) return std::nullopt;
  // The null vector of the DLT system, via its 9x9 normal matrix (the points are normalised,
  // so squaring the condition number costs nothing that matters here).
  Eigen::Matrix<double, 9, 9> normal = Eigen::Matrix<double, 9, 9>::Zero();
  for (const LatticeSample& sample : samples) {
    const Eigen::Vector3d g(sample.cell.x(), sample.cell.y(), 1.0);
    const Eigen::Vector2d p = (sample.centre - affine.at_target) / scale;
    Eigen::Matrix<double, 9, 1> row_x;
    Eigen::Matrix<double, 9, 1> row_y;
    row_x << g, Eigen::Vector3d::Zero(), -p.x() * g;
    row_y << Eigen::Vector3d::Zero(), g, -p.y() * g;
    normal += sample.weight * (row_x * row_x.transpose() + row_y * row_y.transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eigen(normal);
  if (eigen.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 9, 1> h = eigen.eigenvectors().col(0);
  const Eigen::Matrix3d m =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(h.data());
  if (std::abs(m(2, 2)) < 1e-9) return std::nullopt;
  LocalMap fit = affine;
  const Eigen::Vector2d translation = m.block<2, 1>(0, 2) / m(2, 2);
  fit.at_target = affine.at_target + scale * translation;
  // d/dg of (M_top g) / (m_3 g) at g = 0.
  fit.linear =
      scale * (m.topLeftCorner<2, 2>() / m(2, 2) - translation * m.block<1, 2>(2, 0) / m(2, 2));
  return fit;
}

// Fits a local map to the assigned cells around `target`, widening the neighbourhood until
// the cells span two dimensions: affine, or a homography where there are cells enough to
// support one. Nearer cells weigh more so that perspective and distortion are followed.
std::optional<LocalMap> FitLocalMap(const std::map<Cell, int>& cells,
                                    const std::vector<Blob>& blobs, const Cell& target) {
  for (int radius = 2; radius <= 4; ++radius) {
    std::vector<LatticeSample> samples;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 3, 2> rhs = Eigen::Matrix<double, 3, 2>::Zero();
    double area_sum = 0.0;
    double weight_sum = 0.0;
    for (int dj = -radius; dj <= radius; ++dj) {
      for (int di = -radius; di <= radius; ++di) {
        const auto it = cells.find({target.first + di, target.second + dj});
        if (it == cells.end()) continue;
        const Blob& blob = blobs[static_cast<std::size_t>(it->second)];
        const double chebyshev = std::max(std::abs(di), std::abs(dj));
        const double weight = 1.0 / (chebyshev * chebyshev);
        const Eigen::Vector3d g(di, dj, 1.0);
        normal += weight * g * g.transpose();
        rhs += weight * g * blob.centre.transpose();
        area_sum += weight * blob.area;
        weight_sum += weight;
        samples.push_back({Eigen::Vector2d(di, dj), blob.centre, weight});
      }
    }
    if (samples.size() < 3) continue;
    // Collinear cells leave the lattice-coordinate covariance singular.
    const Eigen::Vector2d mean = normal.block<2, 1>(0, 2) / weight_sum;
    const Eigen::Matrix2d spread =
        normal.topLeftCorner<2, 2>() / weight_sum - mean * mean.transpose();
    if (spread.determinant() < 1e-3) continue;
    const Eigen::Matrix<double, 3, 2> solution = normal.ldlt().solve(rhs);
    LocalMap affine;
    affine.linear = solution.topRows<2>().transpose();
    affine.at_target = solution.row(2).transpose();
    affine.mean_area = area_sum / weight_sum;
    // Eight parameters want clearly more than four cells; a homography that disagrees wildly
    // with the affine fit is an artefact of noise or of a nearly degenerate layout.
    if (samples.size() >= 6) {
      const std::optional<LocalMap> projective = FitLocalHomography(samples, affine);
      if (projective &&
          (projective->at_target - affine.at_target).norm() < 0.5 * affine.MinStep()) {
        return projective;
      }
    }
    return affine;
  }
  return std::nullopt;
}

// Grows a lattice from a seed candidate. Returns the assigned cells (possibly just the seed).
std::map<Cell, int> GrowLattice(int seed, const std::vector<Blob>& blobs, const PointIndex& index,
                                const BoardSpec& spec) {
  std::map<Cell, int> cells;
  const Blob& s = blobs[static_cast<std::size_t>(seed)];
  const double diameter = s.EquivalentDiameter();
  // Neighbour distance is about diameter / ratio, more along an unforeshortened axis.
  const double search = 2.5 * diameter / spec.dot_diameter_ratio;
  int first = -1;
  int second = -1;
  for (const int candidate : index.Within(s.centre, search)) {
    if (candidate == seed) continue;
    const Blob& c = blobs[static_cast<std::size_t>(candidate)];
    if (!AreasSimilar(c.area, s.area)) continue;
    if (first < 0) {
      // The dot's size relative to its nearest neighbour distance must be plausible for the
      // board's diameter/spacing ratio (loosely: views foreshorten the two differently).
      const double ratio = diameter / (c.centre - s.centre).norm();
      if (ratio < 0.4 * spec.dot_diameter_ratio || ratio > 3.0 * spec.dot_diameter_ratio) {
        return cells;
      }
      first = candidate;
      continue;
    }
    const Eigen::Vector2d a = blobs[static_cast<std::size_t>(first)].centre - s.centre;
    const Eigen::Vector2d b = c.centre - s.centre;
    const double sine = std::abs(a.x() * b.y() - a.y() * b.x()) / (a.norm() * b.norm());
    if (sine > 0.5) {
      second = candidate;
      break;
    }
  }
  cells[{0, 0}] = seed;
  if (first < 0 || second < 0) return cells;
  cells[{1, 0}] = first;
  cells[{0, 1}] = second;

  std::vector<bool> used(blobs.size(), false);
  used[static_cast<std::size_t>(seed)] = true;
  used[static_cast<std::size_t>(first)] = true;
  used[static_cast<std::size_t>(second)] = true;

  const std::size_t max_cells = static_cast<std::size_t>(spec.feature_count());
  std::deque<Cell> frontier;
  std::set<Cell> tried;
  const auto push_neighbours = [&frontier](const Cell& c) {
    frontier.push_back({c.first + 1, c.second});
    frontier.push_back({c.first - 1, c.second});
    frontier.push_back({c.first, c.second + 1});
    frontier.push_back({c.first, c.second - 1});
  };
  for (const auto& [cell, blob] : cells)
    push_neighbours(cell);

  // Cells missed while their neighbourhood was sparse are tried again once it has filled in.
  for (int pass = 0; pass < kMaxGrowthPasses && !frontier.empty(); ++pass) {
    const std::size_t before = cells.size();
    while (!frontier.empty()) {
      const Cell target = frontier.front();
      frontier.pop_front();
      if (cells.count(target) != 0 || !tried.insert(target).second) continue;
      const std::optional<LocalMap> fit = FitLocalMap(cells, blobs, target);
      if (!fit) continue;
      const double tolerance = kCellTolerance * fit->MinStep();
      const std::vector<int> near = index.Within(fit->at_target, tolerance);
      if (near.empty()) continue;
      const int candidate = near.front();
      // The nearest dot belonging to another cell means the prediction is off: leave the cell.
      if (used[static_cast<std::size_t>(candidate)]) continue;
      if (!AreasSimilar(blobs[static_cast<std::size_t>(candidate)].area, fit->mean_area)) continue;
      cells[target] = candidate;
      used[static_cast<std::size_t>(candidate)] = true;
      if (cells.size() > max_cells) return cells;  // larger than the board: not this one
      push_neighbours(target);
    }
    if (cells.size() == before) break;
    tried.clear();
    for (const auto& [cell, blob] : cells)
      push_neighbours(cell);
  }
  return cells;
}

// The lattice's cells as a complete grid: width, height and the blob index of each cell,
// row-major. The seed's basis may be a skewed one (a diagonal taken for an axis under strong
// perspective); a unimodular change of lattice basis makes the grid rectangular again.
struct LatticeGrid {
  int width = 0;
  int height = 0;
  bool complete = false;
  std::vector<int> blobs;
};

LatticeGrid ToGrid(const std::map<Cell, int>& cells) {
  LatticeGrid best;
  std::size_t best_area = std::numeric_limits<std::size_t>::max();
  for (int m00 = -kMaxBasisEntry; m00 <= kMaxBasisEntry; ++m00) {
    for (int m01 = -kMaxBasisEntry; m01 <= kMaxBasisEntry; ++m01) {
      for (int m10 = -kMaxBasisEntry; m10 <= kMaxBasisEntry; ++m10) {
        for (int m11 = -kMaxBasisEntry; m11 <= kMaxBasisEntry; ++m11) {
          if (std::abs(m00 * m11 - m01 * m10) != 1) continue;
          int min_u = std::numeric_limits<int>::max();
          int min_v = min_u;
          int max_u = std::numeric_limits<int>::min();
          int max_v = max_u;
          for (const auto& [cell, blob] : cells) {
            const int u = m00 * cell.first + m01 * cell.second;
            const int v = m10 * cell.first + m11 * cell.second;
            min_u = std::min(min_u, u);
            max_u = std::max(max_u, u);
            min_v = std::min(min_v, v);
            max_v = std::max(max_v, v);
          }
          const std::size_t area = static_cast<std::size_t>(max_u - min_u + 1) *
                                   static_cast<std::size_t>(max_v - min_v + 1);
          if (area >= best_area) continue;
          best_area = area;
          best.width = max_u - min_u + 1;
          best.height = max_v - min_v + 1;
          best.complete = area == cells.size();
          best.blobs.assign(area, -1);
          for (const auto& [cell, blob] : cells) {
            const int u = m00 * cell.first + m01 * cell.second - min_u;
            const int v = m10 * cell.first + m11 * cell.second - min_v;
            best.blobs[static_cast<std::size_t>(v * best.width + u)] = blob;
          }
        }
      }
    }
  }
  return best;
}

// The dots of the board in grid order (row-major, spec.cols per row), or an error that says
// what was found instead.
Expected<std::vector<const Blob*>> AssembleGrid(const std::vector<Blob>& blobs,
                                                const BoardSpec& spec) {
  const std::string wanted = std::to_string(spec.cols) + "x" + std::to_string(spec.rows);
  if (blobs.size() < static_cast<std::size_t>(spec.feature_count())) {
    return MakeError(ErrorCode::kNotFound, "no " + wanted + " dot grid: only " +
                                               std::to_string(blobs.size()) +
                                               " dot candidate(s) in the image");
  }
  const PointIndex index(blobs);
  std::vector<bool> visited(blobs.size(), false);
  LatticeGrid largest;
  std::size_t largest_count = 0;
  bool oversized = false;
  for (std::size_t seed = 0; seed < blobs.size(); ++seed) {
    if (visited[seed]) continue;
    const std::map<Cell, int> cells = GrowLattice(static_cast<int>(seed), blobs, index, spec);
    // Seeds inside a lattice already grown would grow the same lattice again.
    for (const auto& [cell, blob] : cells)
      visited[static_cast<std::size_t>(blob)] = true;
    if (cells.size() > static_cast<std::size_t>(spec.feature_count())) {
      oversized = true;
      continue;
    }
    if (cells.size() < 4) continue;
    LatticeGrid grid = ToGrid(cells);
    if (grid.complete && grid.width == spec.cols && grid.height == spec.rows) {
      std::vector<const Blob*> ordered;
      for (const int blob : grid.blobs)
        ordered.push_back(&blobs[static_cast<std::size_t>(blob)]);
      return ordered;
    }
    if (grid.complete && grid.width == spec.rows && grid.height == spec.cols) {
      // Transposed: rows of the lattice are the board's columns.
      std::vector<const Blob*> ordered;
      for (int row = 0; row < spec.rows; ++row) {
        for (int col = 0; col < spec.cols; ++col) {
          const int blob = grid.blobs[static_cast<std::size_t>(col * grid.width + row)];
          ordered.push_back(&blobs[static_cast<std::size_t>(blob)]);
        }
      }
      return ordered;
    }
    if (cells.size() > largest_count) {
      largest_count = cells.size();
      largest = std::move(grid);
    }
  }
  std::string message =
      "no " + wanted + " dot grid among " + std::to_string(blobs.size()) + " dot candidates";
  if (largest_count > 0) {
    message += "; the largest grid found has " + std::to_string(largest_count) + " dots in " +
               std::to_string(largest.width) + "x" + std::to_string(largest.height) +
               (largest.complete ? "" : " (incomplete)") +
               " (is the board partly outside the image or are dots missed?)";
  }
  if (oversized) message += "; a grid with more dots than the board was seen";
  return MakeError(ErrorCode::kNotFound, message);
}

// Elliptical window around a dot: the thresholded dot's moment ellipse grown by a margin.
class DotWindow {
 public:
  DotWindow(const Eigen::Matrix2d& cov, double margin) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(cov);
    m_axes = eigen.eigenvectors();
    // Semi-axes of the filled ellipse with these moments are 2 sqrt(eigenvalue).
    m_semi_axes = (2.0 * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt()).array() + margin;
  }

  // Signed distance, pixels (approximately), of an offset from the window centre beyond the
  // window's edge: negative inside.
  double DistanceBeyond(const Eigen::Vector2d& offset) const {
    const Eigen::Vector2d local = m_axes.transpose() * offset;
    const double rho = std::hypot(local.x() / m_semi_axes.x(), local.y() / m_semi_axes.y());
    if (rho < 1e-12) return -m_semi_axes.minCoeff();
    return offset.norm() * (1.0 - 1.0 / rho);
  }

  // Extent of the window along a unit direction, pixels.
  double Extent(const Eigen::Vector2d& direction) const {
    const Eigen::Vector2d local = m_axes.transpose() * direction;
    return 1.0 / std::hypot(local.x() / m_semi_axes.x(), local.y() / m_semi_axes.y());
  }

  double MaxSemiAxis() const { return m_semi_axes.maxCoeff(); }

 private:
  Eigen::Matrix2d m_axes;
  Eigen::Vector2d m_semi_axes;
};

// Intensity-weighted centroid of (background - image) over the window, re-centred until it
// settles. `dark_dots` is the image with dark dots. Returns nothing when the window leaves
// the image or the dot has no contrast.
std::optional<Eigen::Vector2d> RefineCentroid(const cv::Mat& dark_dots, const Blob& blob,
                                              double margin, double ring_width) {
  const DotWindow window(blob.cov, margin);
  // The window's soft edge spans DistanceBeyond in [-0.5, 0.5]; the ring lies beyond it.
  const double ring_inner = 0.5;
  const double ring_outer = ring_inner + ring_width;
  const double reach = window.MaxSemiAxis() + ring_outer + 1.0;
  Eigen::Vector2d centre = blob.centre;
  for (int iteration = 0; iteration < kMaxCentroidIterations; ++iteration) {
    const int x0 = static_cast<int>(std::floor(centre.x() - reach));
    const int x1 = static_cast<int>(std::ceil(centre.x() + reach));
    const int y0 = static_cast<int>(std::floor(centre.y() - reach));
    const int y1 = static_cast<int>(std::ceil(centre.y() + reach));
    if (x0 < 0 || y0 < 0 || x1 >= dark_dots.cols || y1 >= dark_dots.rows) return std::nullopt;

    // Background: a plane fitted to the ring (least squares in offsets from the centre), so
    // that an illumination gradient across the dot adds no first moment.
    std::vector<std::array<double, 3>> ring;  // dx, dy, intensity
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* row = dark_dots.ptr<std::uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d offset(x - centre.x(), y - centre.y());
        const double beyond = window.DistanceBeyond(offset);
        if (beyond >= ring_inner && beyond <= ring_outer) {
          ring.push_back({offset.x(), offset.y(), static_cast<double>(row[x])});
        }
      }
    }
    if (ring.size() < 8) return std::nullopt;
    Eigen::Vector3d plane = Eigen::Vector3d::Zero();
    std::vector<bool> inlier(ring.size(), true);
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < ring.size(); ++k) {
        if (!inlier[k]) continue;
        const Eigen::Vector3d g(1.0, ring[k][0], ring[k][1]);
        normal += g * g.transpose();
        rhs += g * ring[k][2];
      }
      plane = normal.ldlt().solve(rhs);
      if (pass == 1) break;
      // Drop ring pixels that are not background (a neighbour's blur, a board edge, a mark).
      std::vector<double> residuals;
      residuals.reserve(ring.size());
      for (const auto& r : ring) {
        residuals.push_back(std::abs(r[2] - (plane[0] + plane[1] * r[0] + plane[2] * r[1])));
      }
      std::vector<double> sorted = residuals;
      std::nth_element(sorted.begin(),
                       sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double limit = std::max(3.0 * 1.4826 * sorted[sorted.size() / 2], 3.0);
      std::size_t kept = 0;
      for (std::size_t k = 0; k < ring.size(); ++k) {
        inlier[k] = residuals[k] <= limit;
        if (inlier[k]) ++kept;
      }
      if (kept < 8) break;
    }

    // The weights are not clipped at zero: noise in the background then averages out
    // instead of adding a positive mass spread over the window.
    double mass = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    double peak = 0.0;
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* row = dark_dots.ptr<std::uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d offset(x - centre.x(), y - centre.y());
        const double taper = std::clamp(0.5 - window.DistanceBeyond(offset), 0.0, 1.0);
        if (taper <= 0.0) continue;
        const double background = plane[0] + plane[1] * offset.x() + plane[2] * offset.y();
        const double weight = taper * (background - static_cast<double>(row[x]));
        mass += weight;
        moment += weight * offset;
        peak = std::max(peak, background - static_cast<double>(row[x]));
      }
    }
    // A real dot's mass is a good fraction of its area times its contrast.
    if (!(mass > 0.25 * blob.area * peak) || peak <= 0.0) return std::nullopt;
    const Eigen::Vector2d step = moment / mass;
    centre += step;
    if ((centre - blob.centre).norm() > 0.5 * window.MaxSemiAxis()) return std::nullopt;
    if (step.norm() < kCentroidConvergencePx) break;
  }
  return centre;
}

}  // namespace

Expected<std::vector<Eigen::Vector2d>> DetectDotGrid(const cv::Mat& image_u8, const BoardSpec& spec,
                                                     const DetectorOptions& options) {
  cv::Mat dark_dots;
  if (options.dark_dots) {
    dark_dots = image_u8;
  } else {
    cv::bitwise_not(image_u8, dark_dots);
  }

  const std::vector<Blob> blobs = FindCandidates(dark_dots, spec);
  Expected<std::vector<const Blob*>> grid = AssembleGrid(blobs, spec);
  if (!grid) return grid.error();
  const std::vector<const Blob*>& dots = *grid;

  std::vector<Eigen::Vector2d> centres;
  centres.reserve(dots.size());
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      const Blob& blob = *dots[static_cast<std::size_t>(row * spec.cols + col)];
      // The window and ring must stay clear of the neighbouring dots' blurred edges.
      const DotWindow shape(blob.cov, 0.0);
      double room = std::numeric_limits<double>::infinity();
      const std::array<Cell, 4> steps = {Cell{1, 0}, Cell{-1, 0}, Cell{0, 1}, Cell{0, -1}};
      for (const Cell& step : steps) {
        const int c = col + step.first;
        const int r = row + step.second;
        if (c < 0 || r < 0 || c >= spec.cols || r >= spec.rows) continue;
        const Blob& other = *dots[static_cast<std::size_t>(r * spec.cols + c)];
        const Eigen::Vector2d between = other.centre - blob.centre;
        const double distance = between.norm();
        const Eigen::Vector2d direction = between / distance;
        const DotWindow other_shape(other.cov, 0.0);
        room = std::min(room, distance - shape.Extent(direction) - other_shape.Extent(-direction) -
                                  kNeighbourClearance);
      }
      const double margin = std::clamp(0.5 * room, 0.5, kWindowMargin);
      const double ring = std::clamp(room - margin, kMinRingWidth, kMaxRingWidth);
      const std::optional<Eigen::Vector2d> centre = RefineCentroid(dark_dots, blob, margin, ring);
      if (!centre) {
        return MakeError(ErrorCode::kNotFound,
                         "dot at column " + std::to_string(col) + ", row " + std::to_string(row) +
                             " of the " + std::to_string(spec.cols) + "x" +
                             std::to_string(spec.rows) +
                             " grid cannot be measured (too close to the image border or "
                             "without contrast)");
      }
      centres.push_back(*centre);
    }
  }
  return centres;
}

}  // namespace palace::calib::internal
