// Wind for the simulated aircraft: a steady wind plus Dryden turbulence (MIL-F-8785C low-altitude
// model, also MIL-HDBK-1797), thesis §4.2's wind conditions.
//
// Units: SI throughout. The standard states its scales in feet and knots; the conversions are
// done here once (1 ft = 0.3048 m, 1 kt = 1852/3600 m/s) and only where a formula is not
// dimensionless in feet:
//   h_ft = h_m / 0.3048
//   L_u = L_v = h / (0.177 + 0.000823 h_ft)^1.2   (the formula gives feet; ×0.3048 → m)
//   L_w = h
//   σ_w = 0.1 W20                                  (linear: σ_w [m/s] = 0.1 W20 [m/s])
//   σ_u = σ_v = σ_w / (0.177 + 0.000823 h_ft)^0.4
// W20 (the wind speed at 20 ft): light 15 kt, moderate 30 kt, severe 45 kt. h is clamped to
// [10 ft, 1000 ft], the model's range of validity.
//
// Spectra (one-sided, in temporal frequency ω [rad/s], ∫0^∞ Φ dω = σ²), V the airspeed:
//   Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
//   Φ_w(ω) = σ_w² (L_w / (π V)) (1 + 3 (L_w ω / V)²) / (1 + (L_w ω / V)²)²     (Φ_v likewise)
// Generation (Taylor's frozen turbulence, time constant T = L/V): u is an Ornstein–Uhlenbeck
// process discretised exactly; v and w pass a unit OU process x1 through
// (1 + √3 T s)/(1 + T s) = √3 + (1 − √3)/(1 + T s), i.e. y = σ/√2 (√3 x1 + (1 − √3) x2) with x2
// the first-order lag of x1 (the √2: the unscaled y has variance 2).
//
// Gust axes: u along the steady wind's horizontal direction (north when there is none), v to its
// right, w down; the gust is rotated into NED and added to the steady wind. Angular gusts are
// not modelled. Hover: frozen turbulence needs V > 0, so V is floored at min_airspeed_mps
// (default 5 m/s); the time scales stay finite and the spectra are those at 5 m/s.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"

namespace palace::sim {

enum class TurbulenceLevel { kNone, kLight, kModerate, kSevere };

// "none", "light", "moderate", "severe".
const char* TurbulenceLevelName(TurbulenceLevel level);
// W20, m/s: 0, 15, 30 or 45 kt.
double W20Mps(TurbulenceLevel level);

// Scales and intensities of the low-altitude Dryden model at one height (m, m/s).
struct DrydenScales {
  double L_u_m = 0, L_v_m = 0, L_w_m = 0;
  double sigma_u_mps = 0, sigma_v_mps = 0, sigma_w_mps = 0;
};
// height_m > 0 (clamped to [10 ft, 1000 ft]); a non-finite or non-positive height is an error.
Expected<DrydenScales> DrydenLowAltitude(double height_m, TurbulenceLevel level);
// The same for a W20 given directly (m/s, finite, ≥ 0): e.g. the thesis's §4.2 conditions.
Expected<DrydenScales> DrydenLowAltitudeW20(double height_m, double w20_mps);

// The Dryden one-sided spectra above, (m/s)² per (rad/s).
double DrydenPsdLongitudinal(double omega_radps, double sigma_mps, double L_m, double V_mps);
double DrydenPsdTransverse(double omega_radps, double sigma_mps, double L_m, double V_mps);

struct WindOptions {
  Eigen::Vector3d steady_inertial_mps = Eigen::Vector3d::Zero();  // N, E, D
  TurbulenceLevel level = TurbulenceLevel::kNone;
  // When ≥ 0, this W20 (m/s) replaces the level's: intensities between the MIL levels, such as
  // the thesis's §4.2 turbulence (10 / 50 / 90 % of the RMAX's 4.5 m/s safe wind).
  double w20_override_mps = -1.0;
  TimeUs step_us = 10'000;  // the shaping filters' fixed step (100 Hz)
  double min_airspeed_mps = 5.0;
  std::uint32_t seed = 1;
};

class WindModel {
 public:
  // Refuses non-finite wind, a step outside [100 µs, 100 ms], a floor airspeed ≤ 0.
  static Expected<WindModel> Create(const WindOptions& options);

  // Advances the shaping filters by one step at the given height above ground and airspeed
  // (floored); refuses non-finite inputs and leaves the state unchanged then.
  Status Step(double height_m, double airspeed_mps);

  // Steady wind plus the current gust, NED, m/s.
  Eigen::Vector3d wind_inertial_mps() const;
  // The current gust in its (u, v, w) axes, m/s.
  const Eigen::Vector3d& gust_uvw_mps() const { return m_gust_uvw_mps; }
  const WindOptions& options() const { return m_options; }

 private:
  explicit WindModel(const WindOptions& options);
  WindOptions m_options;
  Eigen::Matrix3d m_R_inertial_from_gust = Eigen::Matrix3d::Identity();
  // Raw mt19937 bits mapped to normals in wind.cpp (as sim/deterministic_random.hpp does):
  // identical on every standard library.
  std::mt19937 m_engine;
  double m_u = 0;             // σ_u-scaled OU state
  double m_v1 = 0, m_v2 = 0;  // unit OU and its lag, v axis
  double m_w1 = 0, m_w2 = 0;  // w axis
  Eigen::Vector3d m_gust_uvw_mps = Eigen::Vector3d::Zero();
};

}  // namespace palace::sim
