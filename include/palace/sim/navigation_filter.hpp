// The vehicle's own navigation, what the flight controller flies on (CLAW's role, thesis §3.2):
// accelerometer prediction corrected by position fixes that arrive late and carry their
// measurement time — GPS, or after step 7 palace's position estimate alone. A fix is compared
// with the estimate *at its own time* (a ring of past estimates), so transport latency delays
// the correction but does not bias it (the §3.4 lesson). Second-order complementary filter:
// per fix, p += Kp e, v += Kv e with Kp = 2ζωT, Kv = ω²T (T the fix interval).
#pragma once

#include <Eigen/Core>
#include <array>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/sim/flight_controller.hpp"

namespace palace::sim {

struct NavigationFilterOptions {
  double bandwidth_radps = 1.5;  // ω: the fixes' weight against the inertial prediction
  double damping = 0.7;          // ζ
};

Status ValidateNavigationFilterOptions(const NavigationFilterOptions& options);

class NavigationFilter {
 public:
  // History of past estimates: 4 s at the vehicle step, the longest latency a fix may have.
  static constexpr int kHistory = 800;

  static Expected<NavigationFilter> Create(const NavigationFilterOptions& options,
                                           const Eigen::Vector3d& p0_inertial_m, TimeUs t0_us);
  // Advance to t_us with the measured inertial acceleration (gravity removed), NED.
  void Predict(const Eigen::Vector3d& a_inertial_mps2, TimeUs t_us);
  // A fix measured at fix_t_us (≤ now, within the history). v_fix may be null (vision).
  // interval_s: time since the previous fix of this source (sets the gains).
  Status Correct(TimeUs fix_t_us, const Eigen::Vector3d& p_fix_inertial_m,
                 const Eigen::Vector3d* v_fix_inertial_mps, double interval_s);
  // Re-initialise on the truth (before take-off: the vehicle is surveyed in on the ground).
  void Reset(const Eigen::Vector3d& p_inertial_m, const Eigen::Vector3d& v_inertial_mps,
             TimeUs t_us);

  const NavigationEstimate& estimate() const { return m_estimate; }
  TimeUs t_us() const { return m_t_us; }

 private:
  struct Past {
    TimeUs t_us;
    Eigen::Vector3d p, v;
  };
  NavigationFilter(const NavigationFilterOptions& options) : m_options(options) {}
  const Past* At(TimeUs t_us) const;

  NavigationFilterOptions m_options;
  NavigationEstimate m_estimate;
  TimeUs m_t_us = 0;
  std::array<Past, kHistory> m_history{};
  int m_head = 0, m_size = 0;  // ring: m_head the next slot
};

}  // namespace palace::sim
