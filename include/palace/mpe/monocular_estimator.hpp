// The monocular position estimator (thesis §2.3, §3.3 steps 6 and 9(d), §3.4): attitude and
// laser-range samples, and (exposure time, tracked pixel) pairs, in; the vehicle's position at
// the exposure time out.
//
//   * Landing point: InitialiseLandingPoint with the vehicle's GPS position at site selection
//     (§2.3.2): p_landing = p_gps + view. Thereafter p_vehicle = p_landing − view.
//   * Re-initialisation on a new landing point (§3.3, first detail): the new point's position
//     is derived from the CURRENT estimate — the vehicle position given by the old point and
//     its pixel in the same image — never from GPS, so the output does not jump.
//   * Synchronisation (§3.4): attitude and range are interpolated at the image's exposure time
//     from histories indexed by their source stamps (sample_history.hpp). An exposure newer
//     than the samples answers kAttitudeUnavailable / kRangeUnavailable with query
//     kNotYetAvailable (MpeEstimate::retry_later()): call again when later samples have come.
//     `synchronise = false` uses the newest samples instead, the original system's failure.
//   * Every estimate carries its exposure time and latency (now − exposure); an estimate that
//     cannot be made is valid = false with a status and NaN position, never a held or jumped
//     value.
// Single-threaded (the mission manager's 10 Hz loop). Nothing allocates after Create.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/mpe/mpe_status.hpp"
#include "palace/mpe/sample_history.hpp"
#include "palace/mpe/view_geometry.hpp"

namespace palace::mpe {

struct MonocularEstimatorOptions {
  MpeLimits limits;
  SampleHistoryOptions attitude_history;  // defaults: 100 Hz attitude, 50 ms widest gap
  SampleHistoryOptions range_history = {64, 2'000'000, 250'000, 2'000};  // laser at ≥ 5 Hz
  // false: use the newest attitude and range whatever their stamps (thesis §3.4's failure;
  // for tests and comparisons only).
  bool synchronise = true;
  // The laser gate (LaserGate, per Estimate): assumption 2 (the feature lies at the laser
  // spot's height) holds only where the ground is known flat, within laser_trust_radius_m of
  // the feature (the site SLAD chose is flat over the lander's base); and a laser height
  // farther than laser_gate_m + laser_gate_fraction × the expected height from it has hit a
  // car roof or a box, not the landing point's plane. Either way: no estimate
  // (kLaserOffLandingPlane).
  double laser_trust_radius_m = 1.5;
  double laser_gate_m = 0.5;
  double laser_gate_fraction = 0.02;

  Status Validate() const;
};

// What an estimate's laser range is checked against (the options' laser gate); nothing by
// default, as the thesis.
struct LaserGate {
  bool spot_near_feature = false;  // the spot within laser_trust_radius_m of the feature
  // The landing point's depth below the vehicle's predicted position at the exposure (e.g. the
  // navigation's, when it is on vision: a GPS height wanders by a metre in seconds).
  std::optional<double> expected_height_m;
  double extra_tolerance_m = 0;  // added to the options' height tolerance (an older expectation)
};

struct MpeEstimate {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  bool valid = false;
  MpeStatus status = MpeStatus::kNoLandingPoint;
  // The vehicle's body reference point, inertial NED, metres; NaN unless valid.
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Constant(kNaN);
  // Body reference point → tracked feature, inertial axes (NaN unless the geometry solved).
  Eigen::Vector3d view_inertial_m = Eigen::Vector3d::Constant(kNaN);
  // The laser spot → the feature, north and east, metres, the feature taken at the spot's
  // height (NaN unless the laser's geometry solved; set for refused estimates too: the
  // centring moves the vehicle by it to put the spot on the site).
  Eigen::Vector2d spot_to_feature_ne_m = Eigen::Vector2d::Constant(kNaN);
  // Body reference point above the laser spot (eq. 2.13 / 3.1 generalised).
  double height_m = kNaN;
  TimeUs t_us = 0;        // the image's exposure time: the estimate is of this instant
  TimeUs latency_us = 0;  // now_us − t_us at computation

  // The inputs used, and how they were found.
  EulerAngles attitude;
  double range_m = kNaN;
  SampleQuery attitude_query = SampleQuery::kEmpty;
  SampleQuery range_query = SampleQuery::kEmpty;
  // Exposure time − the stamp of the attitude and range used (0 when synchronised and
  // interpolated; the samples' age in the unsynchronised mode).
  TimeUs attitude_age_us = 0;
  TimeUs range_age_us = 0;
  // The height used was the caller's (the landing point placed on a known ground plane), not
  // the laser's.
  bool height_from_prior = false;

  // The samples for the exposure have not all arrived yet: try the same image again later.
  bool retry_later() const {
    return (status == MpeStatus::kAttitudeUnavailable &&
            attitude_query == SampleQuery::kNotYetAvailable) ||
           (status == MpeStatus::kRangeUnavailable && range_query == SampleQuery::kNotYetAvailable);
  }
};

class MonocularEstimator {
 public:
  static Expected<MonocularEstimator> Create(const MpeGeometry& geometry,
                                             const MonocularEstimatorOptions& options = {});

  // Samples stamped at their source (measurement) time. A range outside the limits' sensor
  // range is rejected and counted invalid, so interpolation never mixes a bad return in.
  SampleInsert AddAttitude(TimeUs t_us, const EulerAngles& attitude);
  SampleInsert AddRange(TimeUs t_us, double range_m);

  // §2.3.2: the landing point seen at `pixel` in the image exposed at exposure_t_us, placed
  // at p_vehicle_inertial_m (the GPS position at the exposure) + view. On success the returned
  // estimate's position is p_vehicle_inertial_m; on failure the landing point is unchanged.
  MpeEstimate InitialiseLandingPoint(TimeUs exposure_t_us, const Eigen::Vector2d& pixel,
                                     const Eigen::Vector3d& p_vehicle_inertial_m, TimeUs now_us);
  // The same with the landing point's ground plane known (ground_d_m, inertial down, e.g. from
  // stereo: SLAD's site) instead of taken from the laser: the view is solved at the height
  // ground_d_m − p_vehicle_inertial_m.z(). The laser spot need not lie on that plane (at the
  // survey picture it is at the image centre, the site anywhere in the image). Needs the
  // attitude at the exposure, not the range.
  MpeEstimate InitialiseLandingPointOnGround(TimeUs exposure_t_us, const Eigen::Vector2d& pixel,
                                             const Eigen::Vector3d& p_vehicle_inertial_m,
                                             double ground_d_m, TimeUs now_us);
  // §3.3: the tracker moves from the old landing point (pixel_old) to a new one (pixel_new) in
  // the image exposed at exposure_t_us. The vehicle position is estimated from the old point
  // and pixel_old, and the new point placed relative to it: the returned estimate (from the new
  // point) equals that position, so the output is continuous. On failure nothing changes.
  MpeEstimate ReinitialiseLandingPoint(TimeUs exposure_t_us, const Eigen::Vector2d& pixel_old,
                                       const Eigen::Vector2d& pixel_new, TimeUs now_us);
  // The vehicle position at exposure_t_us from the tracked pixel of that image, its laser
  // range through `gate`.
  MpeEstimate Estimate(TimeUs exposure_t_us, const Eigen::Vector2d& pixel, TimeUs now_us,
                       const LaserGate& gate = {});

  bool has_landing_point() const { return m_has_landing_point; }
  // Inertial NED, metres. Precondition: has_landing_point().
  const Eigen::Vector3d& landing_point_inertial_m() const { return m_landing_point_inertial_m; }
  void ClearLandingPoint() { m_has_landing_point = false; }

  const AttitudeHistory& attitude_history() const { return m_attitude; }
  const RangeHistory& range_history() const { return m_range; }
  const MpeGeometry& geometry() const { return m_geometry; }
  const MonocularEstimatorOptions& options() const { return m_options; }

 private:
  MonocularEstimator(const MpeGeometry& geometry, const MonocularEstimatorOptions& options)
      : m_geometry(geometry),
        m_options(options),
        m_attitude(options.attitude_history),
        m_range(options.range_history) {}
  // The view vector at the exposure: samples found, geometry solved. estimate->valid stays
  // false; the caller sets the position. The feature's depth: prior_height_m when given, else
  // the laser's height, which must pass `gate`.
  bool SolveAt(TimeUs exposure_t_us, const Eigen::Vector2d& pixel, TimeUs now_us,
               const LaserGate& gate, std::optional<double> prior_height_m, MpeEstimate* estimate);
  // The spot's distance from the feature on the ground and the laser's height, against gate.
  bool PassesLaserGate(double spot_to_feature_m, double height_m, const LaserGate& gate) const;
  void PlaceLandingPoint(const Eigen::Vector3d& p_vehicle_inertial_m, MpeEstimate* e);

  MpeGeometry m_geometry;
  MonocularEstimatorOptions m_options;
  AttitudeHistory m_attitude;
  RangeHistory m_range;
  bool m_has_landing_point = false;
  Eigen::Vector3d m_landing_point_inertial_m = Eigen::Vector3d::Zero();
};

}  // namespace palace::mpe
