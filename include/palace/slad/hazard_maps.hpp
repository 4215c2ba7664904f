// SLAD's hazard maps on an elevation map (thesis §2.1.3, eqs. 2.4–2.5, Fig. 2.7).
//
//   filled Z          the elevation with the gaps that cannot hide a hazard closed. SLAD
//                      resolves obstacles down to its Z̄ window (smoothing_cells): a narrower one
//                      is averaged over the window by its share of it even where seen. Unknown
//                      cells that no wholly unknown window-sized square covers (isolated invalid
//                      pixels, speckles, slivers) take the mean of the known cells in their
//                      window; the rest (an opening of the unknown cells by that square) stay
//                      unknown, hazard (hides_hazard);
//   slope A(r, c)      angle from vertical of the normal of the least-squares plane through the
//                      known cells of the lander-sized square window centred on the cell;
//   roughness R(r, c)  |Z̄(r, c) − plane(r, c)|, Z̄ the elevation averaged over a small window
//                      (smoothing_cells) so that range noise does not read as rocks, the plane
//                      fitted over a 1 m square (roughness_window_m): over the lander's window
//                      a car 1.4 m away would lift the plane and mark bare ground beside it as
//                      rough, fattening every obstacle by a footprint radius before D_min adds
//                      its own (the final footprint check fits the whole disk);
//   hazard             the 1 m plane steeper than A_max (a ramp, an object's side), R > R_limit
//                      (a scalar, or per cell: the dynamic limit; NaN where the range is too
//                      noisy to judge), or unknown (no data, or too few known cells in the 1 m
//                      window to fit a plane). Local on purpose: A, over the lander's window,
//                      would mark bare ground up to half a base from a car as hazard and D_min
//                      would then add its own half base; A enters the cost, and a site's own
//                      disk is fitted before it is returned. A cell out of limits but below its own
//                      plane, within the plane's window of a hazard that stands above its own
//                      plane, is that hazard's fringe (bare ground whose plane a car lifts) and
//                      no hazard, so obstacles are not fattened by half the window; below its
//                      plane with no such hazard near (a pit, a dip), it is one;
//   distance D(r, c)   Euclidean distance to the nearest hazard cell centre (exact transform);
//                      cells of the map's border count as hazard beyond it (unseen = unsafe);
//   cost C(r, c)       1 where hazardous, D < D_min (eq. 2.4) or A unknown (too little of the
//                      lander's window seen), else A·R / (A_max·R_max)
//                      (eq. 2.5, R_max the lander's, so noisy far cells cost more) plus a
//                      clearance term that prefers up to one lander base of
//                      room beyond D_min (ours);
//   smoothed cost      the cost averaged with its neighbours (3×3), as §2.1.3 ends.
// Slope and roughness come from window sums of plane-fit moments (running sums), so every cell
// costs the same whatever the window.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/slad/elevation_map.hpp"
#include "palace/slad/grid_filters.hpp"
#include "palace/slad/window_moments.hpp"

namespace palace::slad {

struct HazardOptions {
  double lander_base_m = 3.0;                 // footprint diameter (§4.1.3)
  double max_slope_rad = 0.2617993877991494;  // A_max, 15°
  double roughness_limit_m = 0.15;  // R_limit used for this map (R_max or the dynamic one)
  double max_roughness_m = 0.15;    // R_max, eq. 2.5's normaliser
  double distance_margin_m = 0.1;   // D_min = base / 2 + margin
  int smoothing_cells = 3;          // odd window of Z̄
  double roughness_window_m = 1.0;  // square of the roughness plane (≤ the base)
  double min_known_fraction = 0.6;  // of the plane window, else the cell is unknown
  double clearance_weight = 0.5;    // the clearance term's weight in the cost
};
Status ValidateHazardOptions(const HazardOptions& options);

struct HazardMaps {
  cv::Mat filled_m;           // CV_32FC1, the elevation with small gaps closed, NaN unknown
  cv::Mat hides_hazard;       // CV_8UC1, 1 where unknown ground is wide enough to hide a hazard
  cv::Mat smoothed_m;         // CV_32FC1, Z̄
  cv::Mat roughness_limit_m;  // CV_32FC1, the limit in force per cell
  cv::Mat slope_rad;          // CV_32FC1, NaN unknown
  cv::Mat roughness_m;        // CV_32FC1, NaN unknown
  cv::Mat plane_m;            // CV_32FC1, the fitted plane's elevation at each cell centre
  cv::Mat hazard;             // CV_8UC1, 1 hazard (including unknown), 0 clear
  cv::Mat distance_m;         // CV_32FC1, distance to the nearest hazard
  cv::Mat cost;               // CV_32FC1 in [0, 1], eq. 2.4–2.5
  cv::Mat smoothed_cost;      // CV_32FC1
  double d_min_m = 0;         // base / 2 + margin
  // Working images, reused.
  detail::WindowMoments window_moments;
  detail::DistanceScratch distance_scratch;
  cv::Mat fringe_source, near_source, row_any;
  std::vector<int> column_counts;
};

// roughness_limit_m: CV_32FC1 of the map's size, the limit per cell, or empty for
// options.roughness_limit_m everywhere. out's images are reused across calls of one grid size.
Status ComputeHazardMaps(const ElevationMap& map, const HazardOptions& options,
                         const cv::Mat& roughness_limit_m, HazardMaps* out);

}  // namespace palace::slad
