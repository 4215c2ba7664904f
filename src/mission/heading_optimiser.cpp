#include "palace/mission/heading_optimiser.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

namespace palace::mission {
namespace {

// 0 at or below lo, 1 at or above hi, linear between.
double Ramp(double v, double lo, double hi) {
  return std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
}

double WrapPi(double a) {
  return std::remainder(a, 2 * kPi);
}

// R1's membership: the shadow's disk wholly outside the view, by the angle between the optical
// axis and the disk's near edge.
double ShadowOut(const HeadingInputs& in, const HeadingView& view, double heading_rad) {
  if (!std::isfinite(in.sun_azimuth_rad) || !std::isfinite(in.sun_elevation_rad) ||
      in.sun_elevation_rad <= 0)
    return 1;
  // NED, the camera at the origin h above the ground: the shadow lies h / tan(e) away, opposite
  // the sun.
  const double h = view.height_m, e = in.sun_elevation_rad;
  const double away = in.sun_azimuth_rad + kPi, reach = h / std::tan(e);
  const Eigen::Vector3d to_shadow(reach * std::cos(away), reach * std::sin(away), h);
  const double c = std::cos(view.camera_pitch_rad);
  const Eigen::Vector3d axis(c * std::cos(heading_rad), c * std::sin(heading_rad),
                             -std::sin(view.camera_pitch_rad));
  const double distance = to_shadow.norm();
  const double angle = std::acos(std::clamp(axis.dot(to_shadow) / distance, -1.0, 1.0));
  const double radius = std::atan(view.shadow_radius_m / distance);
  return Ramp(angle - radius, view.half_fov_rad, view.half_fov_rad + DegToRad(5));
}

}  // namespace

Status ValidateHeadingInputs(const HeadingInputs& in) {
  auto bad = [](const std::string& what) { return MakeError(ErrorCode::kInvalidArgument, what); };
  auto unknown_or_finite = [](double v) { return std::isnan(v) || std::isfinite(v); };
  if (!unknown_or_finite(in.wind_from_rad) || !unknown_or_finite(in.sun_azimuth_rad))
    return bad("wind_from_rad and sun_azimuth_rad must be finite or NaN (not known)");
  if (!(std::isnan(in.wind_speed_mps) || (in.wind_speed_mps >= 0 && in.wind_speed_mps < 100)))
    return bad("wind_speed_mps must be in [0, 100) or NaN (not known), got " +
               std::to_string(in.wind_speed_mps));
  if (!(std::isnan(in.sun_elevation_rad) ||
        (in.sun_elevation_rad >= -kPi / 2 && in.sun_elevation_rad <= kPi / 2)))
    return bad("sun_elevation_rad must be in [-pi/2, pi/2] or NaN (not known)");
  if (!(std::isnan(in.windy) || (in.windy >= 0 && in.windy <= 1)))
    return bad("windy must be in [0, 1] or NaN (not known)");
  const double unit[] = {in.turbulence, in.weight_wind, in.weight_turbulence, in.weight_sun};
  const char* names[] = {"turbulence", "weight_wind", "weight_turbulence", "weight_sun"};
  for (int i = 0; i < 4; ++i)
    if (!(unit[i] >= 0 && unit[i] <= 1))
      return bad(std::string(names[i]) + " must be in [0, 1], got " + std::to_string(unit[i]));
  return Status::Ok();
}

Expected<HeadingChoice> OptimiseHeading(const HeadingInputs& in, const HeadingView& view,
                                        double preferred_heading_rad) {
  PALACE_RETURN_IF_ERROR(ValidateHeadingInputs(in));
  if (!std::isfinite(preferred_heading_rad) || !(view.height_m > 0) ||
      !(view.half_fov_rad > 0 && view.half_fov_rad < kPi / 2) || !(view.shadow_radius_m >= 0) ||
      !(view.camera_pitch_rad >= -kPi / 2 && view.camera_pitch_rad <= 0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "the heading's view needs a finite preferred heading, a height > 0, a half "
                     "field of view in (0, pi/2), a shadow radius >= 0 and a camera pitch in "
                     "[-pi/2, 0]");
  const bool wind_known = std::isfinite(in.wind_from_rad);
  const double windy = std::isfinite(in.wind_speed_mps) ? Ramp(in.wind_speed_mps, 1, 5)
                       : std::isfinite(in.windy)        ? in.windy
                                                        : 0;
  const double importance =
      wind_known ? std::max(in.weight_wind * windy, in.weight_turbulence * in.turbulence) : 0;
  const auto evaluate = [&](double psi) {
    const double into = wind_known ? 0.5 * (1 + std::cos(psi - in.wind_from_rad)) : 1;
    const double shadow = ShadowOut(in, view, psi);
    const double score = (1 - in.weight_sun * (1 - shadow)) * (1 - importance * (1 - into));
    return HeadingChoice{WrapPi(psi), score, into, shadow, importance};
  };
  // The preferred heading first: it wins every tie (calm, no sun: all score 1), and among the
  // grid's equal scores the nearest to it.
  HeadingChoice best = evaluate(preferred_heading_rad);
  double best_distance = 0;
  for (int deg = -179; deg <= 180; ++deg) {
    const HeadingChoice c = evaluate(DegToRad(deg));
    const double distance = std::abs(WrapPi(c.heading_rad - preferred_heading_rad));
    if (c.score > best.score + 1e-9 || (c.score > best.score - 1e-9 && distance < best_distance)) {
      best = c;
      best_distance = distance;
    }
  }
  return best;
}

std::optional<HoverWind> WindFromHoverTilt(const EulerAngles& mean_attitude) {
  // The thrust is along the body's −z (up); its horizontal part points up-wind.
  const Eigen::Vector3d up = -RInertialFromBody(mean_attitude).col(2);
  const double horizontal = up.head<2>().norm();
  const double tilt = std::atan2(horizontal, -up.z());
  if (!(tilt >= DegToRad(0.2))) return std::nullopt;
  return HoverWind{std::atan2(up.y(), up.x()), tilt};
}

double WindyFromTilt(double tilt_rad) {
  return Ramp(tilt_rad, DegToRad(1), DegToRad(4));
}

}  // namespace palace::mission
