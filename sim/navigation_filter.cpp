#include "palace/sim/navigation_filter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "format_number.hpp"

namespace palace::sim {

Status ValidateNavigationFilterOptions(const NavigationFilterOptions& o) {
  if (!(o.bandwidth_radps > 0.0 && o.bandwidth_radps <= 20.0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "navigation filter: bandwidth must be in (0, 20] rad/s, got " +
                         internal::FormatNumber(o.bandwidth_radps));
  if (!(o.damping > 0.0 && o.damping <= 2.0))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "navigation filter: damping must be in (0, 2], got " + internal::FormatNumber(o.damping));
  return Status::Ok();
}

Expected<NavigationFilter> NavigationFilter::Create(const NavigationFilterOptions& options,
                                                    const Eigen::Vector3d& p0_inertial_m,
                                                    TimeUs t0_us) {
  PALACE_RETURN_IF_ERROR(ValidateNavigationFilterOptions(options));
  if (!p0_inertial_m.allFinite())
    return MakeError(ErrorCode::kInvalidArgument, "navigation filter: non-finite start");
  NavigationFilter f(options);
  f.Reset(p0_inertial_m, Eigen::Vector3d::Zero(), t0_us);
  return f;
}

void NavigationFilter::Reset(const Eigen::Vector3d& p_inertial_m,
                             const Eigen::Vector3d& v_inertial_mps, TimeUs t_us) {
  m_estimate.p_inertial_m = p_inertial_m;
  m_estimate.v_inertial_mps = v_inertial_mps;
  m_t_us = t_us;
  m_size = 0;
  m_head = 0;
  m_history[0] = {t_us, p_inertial_m, v_inertial_mps};
  m_head = 1;
  m_size = 1;
}

void NavigationFilter::Predict(const Eigen::Vector3d& a_inertial_mps2, TimeUs t_us) {
  const double dt = UsToSeconds(t_us - m_t_us);
  if (dt > 0) {
    m_estimate.p_inertial_m += m_estimate.v_inertial_mps * dt + 0.5 * a_inertial_mps2 * dt * dt;
    m_estimate.v_inertial_mps += a_inertial_mps2 * dt;
  }
  m_t_us = t_us;
  m_history[m_head] = {t_us, m_estimate.p_inertial_m, m_estimate.v_inertial_mps};
  m_head = (m_head + 1) % kHistory;
  m_size = std::min(m_size + 1, kHistory);
}

const NavigationFilter::Past* NavigationFilter::At(TimeUs t_us) const {
  // Newest first: the latest estimate at or before t_us.
  for (int i = 1; i <= m_size; ++i) {
    const Past& past = m_history[(m_head - i + kHistory) % kHistory];
    if (past.t_us <= t_us) return &past;
  }
  return nullptr;
}

Status NavigationFilter::Correct(TimeUs fix_t_us, const Eigen::Vector3d& p_fix_inertial_m,
                                 const Eigen::Vector3d* v_fix_inertial_mps, double interval_s) {
  if (!p_fix_inertial_m.allFinite() || (v_fix_inertial_mps && !v_fix_inertial_mps->allFinite()))
    return MakeError(ErrorCode::kInvalidArgument, "navigation fix: NaN or inf component");
  if (fix_t_us > m_t_us)
    return MakeError(ErrorCode::kInvalidArgument,
                     "navigation fix stamped " + std::to_string(fix_t_us - m_t_us) +
                         " us in the future of vehicle time " + std::to_string(m_t_us));
  const Past* past = At(fix_t_us);
  if (past == nullptr)
    return MakeError(ErrorCode::kInvalidArgument,
                     "navigation fix stamped " + std::to_string(m_t_us - fix_t_us) +
                         " us in the past, older than the filter's history");
  const double T = std::clamp(interval_s, 0.0, 1.0);
  const double w = m_options.bandwidth_radps;
  const double kp = std::min(1.0, 2.0 * m_options.damping * w * T);
  const double kv = w * w * T;
  const Eigen::Vector3d e_p = p_fix_inertial_m - past->p;
  Eigen::Vector3d dp = kp * e_p, dv = kv * e_p;
  if (v_fix_inertial_mps) dv += std::min(1.0, w * T) * (*v_fix_inertial_mps - past->v);
  // The correction applies from the fix's time on: the estimates stored since then move too,
  // so a later, older-stamped fix is compared with what the filter now believes.
  const TimeUs t_fix = past->t_us;
  for (int i = 1; i <= m_size; ++i) {
    Past& p = m_history[(m_head - i + kHistory) % kHistory];
    if (p.t_us < t_fix) break;
    p.p += dp + dv * UsToSeconds(p.t_us - t_fix);
    p.v += dv;
  }
  m_estimate.p_inertial_m += dp + dv * UsToSeconds(m_t_us - t_fix);
  m_estimate.v_inertial_mps += dv;
  return Status::Ok();
}

}  // namespace palace::sim
