// Safe landing area determination (thesis §2.1.3, §4.1.3): a range map → the safest landing
// pixel, or an honest "no safe site" with the reason.
//
// Beyond the thesis:
//   * a dynamic roughness limit from the stereo range-noise model (the thesis's future work,
//     §4.1.3 and ch. 6): the flat ground's apparent roughness grows with range as
//     σ_Z(Z) = Z² σ_d / (f b) (range_map.hpp), so R_limit = max(R_max, k·σ_R) where σ_R is the
//     expected noise of the smoothed elevation at the landing area's range, up to a ceiling
//     (0.3 m) above which the ground is not judged. It is reported, so a user knows the
//     smallest obstacle the answer accounts for at that height. σ_d follows the frame: the
//     stereo's estimate from its images' noise and texture raises it in dim light;
//   * every site is checked before it is returned: all cells of the footprint disk known, the
//     plane over the disk within 80 % of A_max, every cell of the disk within 80 % of R_limit
//     of it (constraint_margin), and no hazard closer than D_min; the lowest-cost candidates are
//     tried in turn and the first that passes is the answer. None passes → no site;
//   * confidence ∈ (0, 1]: the smallest of the margins left on the three constraints, each as a
//     fraction of its limit, scaled by R_max / R_limit (a raised limit lowers confidence).
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/slad/elevation_map.hpp"
#include "palace/slad/hazard_maps.hpp"

namespace palace::slad {

// The stereo noise the roughness limit is derived from.
struct RangeNoiseModel {
  double focal_px = 520.0;  // of the images the range map came from
  double baseline_m = 1.0;
  // 1σ sub-pixel disparity error, calibrated for palace's stereo at nominal light (docs/slad.md).
  double disparity_sigma_px = 0.1;
  // The stereo's own estimate for the frame, from its images' noise and texture
  // (stereo::RefineStats::disparity_sigma_px); NaN: none. The model assumes the larger of the
  // two: a dim or noisy frame raises the limit it needs, and no frame lowers it below the
  // calibration.
  double measured_disparity_sigma_px = std::numeric_limits<double>::quiet_NaN();
  // Pixels whose errors are correlated (the matching window), so that averaging n pixels cuts
  // the noise by √(n / correlated_pixels), not √n.
  double correlated_pixels = 25.0;
  // Frames averaged into the range map (stereo::AverageRanges, hovering) and the correlation of
  // their errors: n frames count as n / (1 + (n − 1)·ρ) independent ones. Measured on rendered
  // flat ground at 30 m, same pose, read noise only between frames: ρ ≈ 0.4 (per 10 cm cell; 4
  // frames cut the noise 1.4×, not 2×: most of the error is tied to the texture).
  int frames = 1;
  double frame_correlation = 0.4;
  double FrameFactor() const;  // √((1 + (n − 1)ρ) / n): the averaged frames' noise over one's
  double DisparitySigma_px() const;  // the σ_d in force: the larger of the two above
  double RangeSigma_m(double range_m) const;
};

struct SladOptions {
  ElevationOptions elevation;
  double lander_base_m = 3.0;
  double max_slope_rad = 0.2617993877991494;  // 15°
  double max_roughness_m = 0.15;
  bool dynamic_roughness = true;  // R_limit from the noise model (false: R_limit = R_max)
  double noise_k = 4.0;  // R_limit ≥ k·σ_R: flat ground's largest excursion over a footprint
  // The dynamic limit's ceiling: where the noise would need more, the ground is too noisy to
  // see obstacles that matter and is not judged (a hazard), so at long range the answer is an
  // honest "no safe site: descend" rather than a guess.
  double max_roughness_limit_m = 0.3;
  RangeNoiseModel noise;
  // Footprint margins demanded of a site: distance to hazard ≥ base/2 + distance margin, where
  // the margin is this many cells plus two pixel footprints at the site's range (obstacle edges
  // are located to about a pixel by stereo and to half a cell by the grid).
  double margin_cells = 1.0;
  double margin_pixels = 2.0;
  // Z̄ window; 0: four pixel footprints, widened until the noise limit fits under the ceiling,
  // but never wider than max_smoothing_m (obstacles narrower than that are averaged away).
  int smoothing_cells = 0;
  double max_smoothing_m = 0.5;
  int max_candidates = 12;  // lowest-cost local minima checked before "no safe site"
  // The footprint must keep this fraction of each limit in hand: slope ≤ (1 − m)·A_max and
  // every cell within (1 − m)·R_limit of the plane ("with margin": docs/slad.md, "The steps").
  double constraint_margin = 0.2;
};
Status ValidateSladOptions(const SladOptions& options);

struct SladSite {
  bool found = false;
  std::string reason;                               // why not, when !found
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // left image (the model's), x right, y down
  Eigen::Vector3d point_level = Eigen::Vector3d::Zero();  // NED axes from the camera, metres
  int row = -1, col = -1;                                 // grid cell
  double confidence = 0;
  double slope_rad = 0, roughness_m = 0, clearance_m = 0;  // measured over the footprint
  // The R_limit in force: over the footprint for a site; for "no safe site", the median over the
  // judged ground (NaN when none was judged, e.g. no range data or all too noisy).
  double roughness_limit_m = std::numeric_limits<double>::quiet_NaN();
  double disparity_sigma_px = 0;  // the noise model's σ_d in force (RangeNoiseModel)
  double distance_margin_m = 0;   // the margin beyond base / 2 in force
  int candidates_checked = 0;
  // "No site" because more than half the seen ground is too noisy to judge at this range: the
  // reason ends "…: descend", and a closer look may answer; row, col and point_level are then
  // the roomiest spot's (the cell farthest from any hazard or unseen ground), where to look.
  bool descend = false;
};

struct SladTimes {
  double points_ms = 0, elevation_ms = 0, hazard_ms = 0, select_ms = 0, total_ms = 0;
};

// Holds the maps of the last run, reused: after the first run of a grid size, a run allocates
// nothing (tested) but the messages it writes: why a candidate failed its footprint check, and
// the reason of a "no safe site".
class Slad {
 public:
  static Expected<Slad> Create(const SladOptions& options);

  // From a range image through the left model (palace_stereo's range.pfm with left_rect.cahvor,
  // or palace_render's with left.cahvor). An empty or all-hole map gives "no safe site", not an
  // error; errors are for inputs that make no sense (size mismatch, NaN attitude).
  Expected<SladSite> Run(const cv::Mat& range_m, const camera::CahvorModel& left_model,
                         const ViewGeometry& view, SladTimes* times = nullptr);
  // From rig-frame points (CV_32FC3 lattice, NaN = none), e.g. a range.ply; the model is only
  // used to find the site's pixel.
  Expected<SladSite> RunOnPoints(const cv::Mat& points_rig, const camera::CahvorModel& left_model,
                                 const ViewGeometry& view, SladTimes* times = nullptr);

  // The stereo's estimate of the next frames' disparity error (RangeNoiseModel::
  // measured_disparity_sigma_px; NaN: none), in force until set again. Out of range (not NaN
  // and not in (0, 10] px) is an error.
  Status SetMeasuredDisparitySigma(double sigma_px);

  const SladOptions& options() const { return m_options; }
  const ElevationMap& elevation() const { return m_elevation; }
  const HazardMaps& maps() const { return m_maps; }

 private:
  // ranges: metres along each point's ray, the points' lattice (the caller's range image, or
  // m_ranges for rig points), so a range image is not copied.
  Expected<SladSite> Timed(std::chrono::steady_clock::time_point t0, const cv::Mat& ranges,
                           const camera::CahvorModel& left_model, const ViewGeometry& view,
                           SladTimes* times);
  Expected<SladSite> Decide(const cv::Mat& ranges, const camera::CahvorModel& left_model,
                            const ViewGeometry& view, SladTimes* times);
  // Decide's stages (slad.cpp).
  struct GroundScale {
    double typical_range_m = 0;  // median range of the seen cells
    double typical_pixel_m = 0;  // one pixel's ground footprint there
    int smoothing_cells = 0;     // the Z̄ window
  };
  struct RoughnessLimitCount {
    int known = 0, noisy = 0;  // cells seen; of them, too noisy to judge
  };
  bool MeasureGroundScale(GroundScale* ground);
  RoughnessLimitCount FillRoughnessLimit(int smoothing_cells);
  double JudgedRoughnessLimit();
  void SelectSite(const camera::CahvorModel& left_model, const ViewGeometry& view,
                  const GroundScale& ground, const RoughnessLimitCount& counted, SladSite* site);
  int NextCandidate(double suppress_cells) const;
  SladOptions m_options;
  camera::CahvorModel m_ray_model;  // the model m_rays belong to
  cv::Mat m_rays, m_points_level, m_ranges, m_limit;
  ElevationMap m_elevation;
  HazardMaps m_maps;
  std::vector<float> m_sample;
  std::vector<int> m_clear, m_taken;  // clear cells, candidates tried (reused)
};

}  // namespace palace::slad
