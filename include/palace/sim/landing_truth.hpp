// The true safe-landing map of a World, for a lander footprint and slope/roughness limits
// (thesis §2.1.3, §4.1.3): what SLAD is judged against.
//
// Definitions (on a regular north-east grid of the world's top surface):
//   height h(n, e)   height above the ground (−D) of the highest surface over the cell centre;
//                    paint and low-texture decals are flat ground.
//   footprint        the disk of diameter lander.base_m centred on the cell.
//   slope            angle from vertical of the normal of the least-squares plane fitted to h
//                    over the footprint (eq. 2.4's A).
//   roughness        the largest |h − plane| over the footprint: a rock anywhere under the lander
//                    counts, not only at its centre (eq. 2.4's R, taken over the footprint).
//   safe             slope ≤ max_slope and roughness ≤ max_roughness: landing centred here
//                    touches nothing out of limits. A SLAD site is a false positive when its
//                    cell is not safe (docs/campaign.md, "Outcomes").
//   distance to hazard   Euclidean distance to the nearest unsafe cell centre (exact transform);
//                    +inf when the grid has none. Hazards outside the grid are not seen.
// Grid layout: row 0 is the northern edge, column 0 the western; cell (r, c) is centred at
// n = center.n + size/2 − (r + ½)·cell, e = center.e − size/2 + (c + ½)·cell.
// Resolution: obstacle outlines are located to ±cell/2 (default 5 cm).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

struct LanderSpec {
  double base_m = 3.0;                    // footprint diameter (§4.1.3)
  double max_slope_rad = DegToRad(15.0);  // A_max
  double max_roughness_m = 0.15;          // R_max
};

struct TruthGrid {
  Eigen::Vector2d center_ne_m = Eigen::Vector2d::Zero();
  double size_m = 60.0;  // square side
  double cell_m = 0.1;
  int cells() const;
};

struct LandingTruth {
  TruthGrid grid;
  LanderSpec lander;
  cv::Mat height_m;              // CV_32FC1 cells × cells
  cv::Mat slope_rad;             // CV_32FC1
  cv::Mat roughness_m;           // CV_32FC1; exact up to max_roughness, a lower bound beyond it
  cv::Mat safe;                  // CV_8UC1: 1 safe, 0 unsafe
  cv::Mat distance_to_hazard_m;  // CV_32FC1

  Eigen::Vector2d CellCenter(int row, int col) const;
  // The cell containing a north-east point; false outside the grid.
  bool CellAt(const Eigen::Vector2d& ne_m, int* row, int* col) const;
  int safe_cells() const;
  // Largest distance to a hazard among safe cells (0 when none is safe): how much room the
  // roomiest safe site has.
  double best_clearance_m() const;
};

// Limits: base 0.5–20 m, slope (0, 60°), roughness > 0, cell 1 cm–1 m, at most 4096 cells a
// side; the grid must lie on the world's ground. Errors name the parameter.
Expected<LandingTruth> ComputeLandingTruth(const World& world, const LanderSpec& lander,
                                           const TruthGrid& grid);

// The square grid (cell_m cells) covering every finite point of a CV_32FC3 NED point image,
// plus a margin of one lander base, clipped to max_size_m and centred on the points' bounds.
// Fails when no point is finite.
Expected<TruthGrid> GridCoveringPoints(const cv::Mat& point_ned, double cell_m, double margin_m,
                                       double max_size_m);

// The truth seen through the camera: per pixel of a CV_32FC3 NED point image, the truth of
// the cell under the point.
struct ImageLandingTruth {
  cv::Mat safe_u8;               // 255 safe, 0 unsafe, 128 unknown (sky or off the grid)
  cv::Mat distance_to_hazard_m;  // CV_32FC1, NaN where unknown
};
ImageLandingTruth LandingTruthInImage(const LandingTruth& truth, const cv::Mat& point_ned);

}  // namespace palace::sim
