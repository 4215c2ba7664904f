#include "palace/mpe/monocular_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace palace::mpe {

Status MonocularEstimatorOptions::Validate() const {
  PALACE_RETURN_IF_ERROR(limits.Validate());
  Status s = attitude_history.Validate();
  if (!s) return s.error().WithContext("attitude history");
  s = range_history.Validate();
  if (!s) return s.error().WithContext("range history");
  if (!(laser_gate_fraction >= 0 && laser_gate_fraction < 1) || !std::isfinite(laser_gate_m) ||
      !(laser_trust_radius_m >= 0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe: the laser gate needs a finite laser_gate_m, a fraction in [0, 1) and a "
                     "trust radius >= 0");
  return Status::Ok();
}

Expected<MonocularEstimator> MonocularEstimator::Create(const MpeGeometry& geometry,
                                                        const MonocularEstimatorOptions& options) {
  PALACE_RETURN_IF_ERROR(options.Validate());
  return MonocularEstimator(geometry, options);
}

SampleInsert MonocularEstimator::AddAttitude(TimeUs t_us, const EulerAngles& attitude) {
  return m_attitude.Add(t_us, attitude);
}

SampleInsert MonocularEstimator::AddRange(TimeUs t_us, double range_m) {
  const MpeLimits& l = m_options.limits;
  // Out of the sensor's range: stored as NaN, so the history counts it invalid and never
  // interpolates across it into a plausible-looking value.
  const bool in_limits = range_m >= l.min_range_m && range_m <= l.max_range_m;
  return m_range.Add(t_us, in_limits ? range_m : MpeEstimate::kNaN);
}

bool MonocularEstimator::SolveAt(TimeUs exposure_t_us, const Eigen::Vector2d& pixel, TimeUs now_us,
                                 const LaserGate& gate, std::optional<double> prior_height_m,
                                 MpeEstimate* e) {
  *e = MpeEstimate{};
  e->t_us = exposure_t_us;
  e->latency_us = now_us - exposure_t_us;
  const AttitudeHistory::Result attitude =
      m_options.synchronise ? m_attitude.Interpolate(exposure_t_us) : m_attitude.Latest();
  e->attitude_query = attitude.status;
  if (!attitude.usable()) {
    e->status = MpeStatus::kAttitudeUnavailable;
    return false;
  }
  e->attitude = attitude.value;
  if (!m_options.synchronise) e->attitude_age_us = exposure_t_us - attitude.after_t_us;
  ViewSolution view;
  if (prior_height_m) {
    e->height_from_prior = true;
    view = SolveViewAtHeight(m_geometry, m_options.limits, pixel, *prior_height_m, attitude.value);
  } else {
    const RangeHistory::Result range =
        m_options.synchronise ? m_range.Interpolate(exposure_t_us) : m_range.Latest();
    e->range_query = range.status;
    if (!range.usable()) {
      e->status = MpeStatus::kRangeUnavailable;
      return false;
    }
    e->range_m = range.value;
    if (!m_options.synchronise) e->range_age_us = exposure_t_us - range.after_t_us;
    view = SolveView(m_geometry, m_options.limits, pixel, range.value, attitude.value);
    if (view.status == MpeStatus::kOk) {
      e->spot_to_feature_ne_m =
          (view.view_inertial_m - view.height.laser_spot_inertial_m).head<2>();
      if (!PassesLaserGate(e->spot_to_feature_ne_m.norm(), view.height.height_m, gate)) {
        e->height_m = view.height.height_m;
        e->status = MpeStatus::kLaserOffLandingPlane;
        return false;
      }
    }
  }
  e->status = view.status;
  if (view.height.status == MpeStatus::kOk) e->height_m = view.height.height_m;
  if (view.status != MpeStatus::kOk) return false;
  e->view_inertial_m = view.view_inertial_m;
  return true;
}

bool MonocularEstimator::PassesLaserGate(double spot_to_feature_m, double height_m,
                                         const LaserGate& gate) const {
  if (gate.spot_near_feature && spot_to_feature_m > m_options.laser_trust_radius_m) return false;
  if (!gate.expected_height_m) return true;
  const double h = *gate.expected_height_m;
  return std::abs(height_m - h) <= m_options.laser_gate_m +
                                       m_options.laser_gate_fraction * std::abs(h) +
                                       std::max(0.0, gate.extra_tolerance_m);
}

void MonocularEstimator::PlaceLandingPoint(const Eigen::Vector3d& p_vehicle_inertial_m,
                                           MpeEstimate* e) {
  if (!p_vehicle_inertial_m.allFinite()) {
    e->status = MpeStatus::kBadPosition;
    return;
  }
  m_landing_point_inertial_m = p_vehicle_inertial_m + e->view_inertial_m;  // §2.3.2
  m_has_landing_point = true;
  e->p_inertial_m = p_vehicle_inertial_m;
  e->valid = true;
}

MpeEstimate MonocularEstimator::InitialiseLandingPoint(TimeUs exposure_t_us,
                                                       const Eigen::Vector2d& pixel,
                                                       const Eigen::Vector3d& p_vehicle_inertial_m,
                                                       TimeUs now_us) {
  MpeEstimate e;
  if (SolveAt(exposure_t_us, pixel, now_us, LaserGate{}, std::nullopt, &e))
    PlaceLandingPoint(p_vehicle_inertial_m, &e);
  return e;
}

MpeEstimate MonocularEstimator::InitialiseLandingPointOnGround(
    TimeUs exposure_t_us, const Eigen::Vector2d& pixel, const Eigen::Vector3d& p_vehicle_inertial_m,
    double ground_d_m, TimeUs now_us) {
  MpeEstimate e;
  if (SolveAt(exposure_t_us, pixel, now_us, LaserGate{}, ground_d_m - p_vehicle_inertial_m.z(), &e))
    PlaceLandingPoint(p_vehicle_inertial_m, &e);
  return e;
}

MpeEstimate MonocularEstimator::ReinitialiseLandingPoint(TimeUs exposure_t_us,
                                                         const Eigen::Vector2d& pixel_old,
                                                         const Eigen::Vector2d& pixel_new,
                                                         TimeUs now_us) {
  // The current estimate, from the old point, at this very image (§3.3: not from GPS).
  const MpeEstimate current = Estimate(exposure_t_us, pixel_old, now_us);
  if (!current.valid) return current;
  return InitialiseLandingPoint(exposure_t_us, pixel_new, current.p_inertial_m, now_us);
}

MpeEstimate MonocularEstimator::Estimate(TimeUs exposure_t_us, const Eigen::Vector2d& pixel,
                                         TimeUs now_us, const LaserGate& gate) {
  MpeEstimate e;
  if (!m_has_landing_point) {
    e.t_us = exposure_t_us;
    e.latency_us = now_us - exposure_t_us;
    return e;  // kNoLandingPoint
  }
  if (!SolveAt(exposure_t_us, pixel, now_us, gate, std::nullopt, &e)) return e;
  e.p_inertial_m = m_landing_point_inertial_m - e.view_inertial_m;
  e.valid = true;
  return e;
}

}  // namespace palace::mpe
