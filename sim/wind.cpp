#include "palace/sim/wind.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "palace/core/frames.hpp"

namespace palace::sim {
namespace {

constexpr double kWindFtToM = 0.3048;
constexpr double kWindKtToMps = 1852.0 / 3600.0;

// Standard normal from raw engine bits (Box–Muller, cosine branch): the same on every platform.
double WindNormal(std::mt19937& engine) {
  const double u1 = (static_cast<double>(engine()) + 0.5) * (1.0 / 4294967296.0);
  const double u2 = static_cast<double>(engine()) * (1.0 / 4294967296.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

}  // namespace

const char* TurbulenceLevelName(TurbulenceLevel level) {
  switch (level) {
    case TurbulenceLevel::kNone:
      return "none";
    case TurbulenceLevel::kLight:
      return "light";
    case TurbulenceLevel::kModerate:
      return "moderate";
    case TurbulenceLevel::kSevere:
      return "severe";
  }
  return "none";
}

double W20Mps(TurbulenceLevel level) {
  switch (level) {
    case TurbulenceLevel::kNone:
      return 0.0;
    case TurbulenceLevel::kLight:
      return 15.0 * kWindKtToMps;
    case TurbulenceLevel::kModerate:
      return 30.0 * kWindKtToMps;
    case TurbulenceLevel::kSevere:
      return 45.0 * kWindKtToMps;
  }
  return 0.0;
}

Expected<DrydenScales> DrydenLowAltitude(double height_m, TurbulenceLevel level) {
  return DrydenLowAltitudeW20(height_m, W20Mps(level));
}

Expected<DrydenScales> DrydenLowAltitudeW20(double height_m, double w20_mps) {
  if (!std::isfinite(w20_mps) || w20_mps < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "Dryden: W20 " + std::to_string(w20_mps) + " m/s must be finite and >= 0");
  }
  if (!std::isfinite(height_m) || height_m <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "Dryden: height " + std::to_string(height_m) + " m must be finite and > 0");
  }
  const double h_m = std::clamp(height_m, 10.0 * kWindFtToM, 1000.0 * kWindFtToM);
  const double h_ft = h_m / kWindFtToM;
  const double base = 0.177 + 0.000823 * h_ft;
  DrydenScales s;
  s.L_u_m = h_m / std::pow(base, 1.2);  // h/(…)^1.2 keeps h's unit: metres in, metres out
  s.L_v_m = s.L_u_m;
  s.L_w_m = h_m;
  s.sigma_w_mps = 0.1 * w20_mps;
  s.sigma_u_mps = s.sigma_w_mps / std::pow(base, 0.4);
  s.sigma_v_mps = s.sigma_u_mps;
  return s;
}

double DrydenPsdLongitudinal(double omega_radps, double sigma_mps, double L_m, double V_mps) {
  const double x = L_m * omega_radps / V_mps;
  return sigma_mps * sigma_mps * (2.0 * L_m / (kPi * V_mps)) / (1.0 + x * x);
}

double DrydenPsdTransverse(double omega_radps, double sigma_mps, double L_m, double V_mps) {
  const double x2 = (L_m * omega_radps / V_mps) * (L_m * omega_radps / V_mps);
  return sigma_mps * sigma_mps * (L_m / (kPi * V_mps)) * (1.0 + 3.0 * x2) /
         ((1.0 + x2) * (1.0 + x2));
}

WindModel::WindModel(const WindOptions& options) : m_options(options), m_engine(options.seed) {
  const Eigen::Vector2d ne(options.steady_inertial_mps.x(), options.steady_inertial_mps.y());
  // Gust u axis along the steady wind (north when calm): the standard's mean-wind axes.
  const double heading_rad = ne.norm() > 1e-6 ? std::atan2(ne.y(), ne.x()) : 0.0;
  m_R_inertial_from_gust = RotZ(heading_rad);
}

Expected<WindModel> WindModel::Create(const WindOptions& options) {
  if (!options.steady_inertial_mps.allFinite()) {
    return MakeError(ErrorCode::kInvalidArgument, "wind: steady wind must be finite");
  }
  if (options.step_us < 100 || options.step_us > 100'000) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "wind: step " + std::to_string(options.step_us) + " us outside [100, 100000]");
  }
  if (!std::isfinite(options.w20_override_mps)) {
    return MakeError(ErrorCode::kInvalidArgument, "wind: w20_override_mps must be finite");
  }
  if (!(options.min_airspeed_mps > 0.0) || !std::isfinite(options.min_airspeed_mps)) {
    return MakeError(ErrorCode::kInvalidArgument, "wind: min_airspeed_mps must be finite and > 0");
  }
  return WindModel(options);
}

Status WindModel::Step(double height_m, double airspeed_mps) {
  if (!std::isfinite(airspeed_mps)) {
    return MakeError(ErrorCode::kInvalidArgument, "wind: airspeed must be finite");
  }
  const double w20_mps =
      m_options.w20_override_mps >= 0.0 ? m_options.w20_override_mps : W20Mps(m_options.level);
  auto scales = DrydenLowAltitudeW20(height_m, w20_mps);
  if (!scales) return scales.error();
  if (w20_mps == 0.0) return Status::Ok();
  const double V = std::max(std::abs(airspeed_mps), m_options.min_airspeed_mps);
  const double dt_s = static_cast<double>(m_options.step_us) * 1e-6;
  // One exact OU step of unit variance: x ← a x + √(1 − a²) n.
  const auto ou = [&](double x, double L_m) {
    const double a = std::exp(-V * dt_s / L_m);
    return a * x + std::sqrt(1.0 - a * a) * WindNormal(m_engine);
  };
  const auto lag = [&](double x2, double x1, double L_m) {
    const double a = std::exp(-V * dt_s / L_m);
    return a * x2 + (1.0 - a) * x1;
  };
  m_u = ou(m_u, scales->L_u_m);
  const double v1 = ou(m_v1, scales->L_v_m);
  m_v2 = lag(m_v2, m_v1, scales->L_v_m);
  m_v1 = v1;
  const double w1 = ou(m_w1, scales->L_w_m);
  m_w2 = lag(m_w2, m_w1, scales->L_w_m);
  m_w1 = w1;
  const double sqrt3 = std::sqrt(3.0);
  m_gust_uvw_mps = {scales->sigma_u_mps * m_u,
                    scales->sigma_v_mps / std::sqrt(2.0) * (sqrt3 * m_v1 + (1.0 - sqrt3) * m_v2),
                    scales->sigma_w_mps / std::sqrt(2.0) * (sqrt3 * m_w1 + (1.0 - sqrt3) * m_w2)};
  return Status::Ok();
}

Eigen::Vector3d WindModel::wind_inertial_mps() const {
  return m_options.steady_inertial_mps + m_R_inertial_from_gust * m_gust_uvw_mps;
}

}  // namespace palace::sim
