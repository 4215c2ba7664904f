#include "palace/mpe/monocular_estimator.hpp"

namespace palace::mpe {

Status MonocularEstimatorOptions::Validate() const {
  PALACE_RETURN_IF_ERROR(limits.Validate());
  Status s = attitude_history.Validate();
  if (!s) return s.error().WithContext("attitude history");
  s = range_history.Validate();
  if (!s) return s.error().WithContext("range history");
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
                                 MpeEstimate* e) {
  *e = MpeEstimate{};
  e->t_us = exposure_t_us;
  e->latency_us = now_us - exposure_t_us;
  const AttitudeHistory::Result attitude =
      m_options.synchronise ? m_attitude.Interpolate(exposure_t_us) : m_attitude.Latest();
  const RangeHistory::Result range =
      m_options.synchronise ? m_range.Interpolate(exposure_t_us) : m_range.Latest();
  e->attitude_query = attitude.status;
  e->range_query = range.status;
  if (!attitude.usable()) {
    e->status = MpeStatus::kAttitudeUnavailable;
    return false;
  }
  if (!range.usable()) {
    e->status = MpeStatus::kRangeUnavailable;
    return false;
  }
  e->attitude = attitude.value;
  e->range_m = range.value;
  if (!m_options.synchronise) {
    e->attitude_age_us = exposure_t_us - attitude.after_t_us;
    e->range_age_us = exposure_t_us - range.after_t_us;
  }
  const ViewSolution view =
      SolveView(m_geometry, m_options.limits, pixel, range.value, attitude.value);
  e->status = view.status;
  if (view.height.status == MpeStatus::kOk) e->height_m = view.height.height_m;
  if (view.status != MpeStatus::kOk) return false;
  e->view_inertial_m = view.view_inertial_m;
  return true;
}

MpeEstimate MonocularEstimator::InitialiseLandingPoint(TimeUs exposure_t_us,
                                                       const Eigen::Vector2d& pixel,
                                                       const Eigen::Vector3d& p_vehicle_inertial_m,
                                                       TimeUs now_us) {
  MpeEstimate e;
  if (!SolveAt(exposure_t_us, pixel, now_us, &e)) return e;
  if (!p_vehicle_inertial_m.allFinite()) {
    e.status = MpeStatus::kBadPosition;
    return e;
  }
  m_landing_point_inertial_m = p_vehicle_inertial_m + e.view_inertial_m;  // §2.3.2
  m_has_landing_point = true;
  e.p_inertial_m = p_vehicle_inertial_m;
  e.valid = true;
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
                                         TimeUs now_us) {
  MpeEstimate e;
  if (!m_has_landing_point) {
    e.t_us = exposure_t_us;
    e.latency_us = now_us - exposure_t_us;
    return e;  // kNoLandingPoint
  }
  if (!SolveAt(exposure_t_us, pixel, now_us, &e)) return e;
  e.p_inertial_m = m_landing_point_inertial_m - e.view_inertial_m;
  e.valid = true;
  return e;
}

}  // namespace palace::mpe
