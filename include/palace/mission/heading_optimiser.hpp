// Step 4 of the landing procedure (thesis §3.3): the heading that gives the vision the best
// images — facing into the wind (Fig. 4.27: the tracker's coherence is best, its drift least,
// heading into the wind; across it the tail rotor fights the gusts in yaw) and keeping the
// helicopter's shadow out of the cameras' view. The thesis names a fuzzy-logic optimisation over
// wind direction, turbulence and sun angle, with its variables set by message, but gives no
// rule base; this is palace's.
//
// Fuzzy sets (memberships in [0, 1]), for a candidate heading ψ:
//   windy       ramp of the wind speed, 0 at 1 m/s, 1 at 5 m/s (the campaign's winds reach 4.5);
//   turbulent   the turbulence input itself (0 calm .. 1 severe);
//   into_wind   (1 + cos(ψ − wind_from)) / 2: 1 facing the wind, 0 with it behind;
//   shadow_out  ramp of the angle between the optical axis and the edge of the shadow's disk,
//               0 at the half field of view, 1 five degrees outside it (no sun: 1).
// Rules, weighted by the message's weights and combined by product:
//   R1  IF shadow_out                                      (weight_sun)
//   R2  IF (windy OR turbulent) THEN into_wind             (weight_wind, weight_turbulence)
//   score(ψ) = [1 − w_sun (1 − shadow_out)] · [1 − importance (1 − into_wind)],
//   importance = max(w_wind · windy, w_turbulence · turbulent)   (OR as max).
// The heading is the best score on a 1° grid; among equal scores (calm, no sun) the one nearest
// the preferred heading (the one flown in on), so that nothing known leaves the plan unchanged.
// The shadow's direction from the camera does not depend on the height (both scale with it):
// only the shadow disk's angular size does.
//
// The wind direction, when no one has sent it, comes from the hover's tilt: the rotor's thrust
// leans into the wind (WindFromHoverTilt), and the tilt itself is the windy input (1° → 0,
// 4° → 1), the speed being unknown.
#pragma once

#include <limits>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::mission {

// The inputs (heading_fuzzy_t's). NaN: not known (that rule is idle).
struct HeadingInputs {
  double wind_from_rad = std::numeric_limits<double>::quiet_NaN();  // NED azimuth it blows from
  double wind_speed_mps = std::numeric_limits<double>::quiet_NaN();
  double turbulence = 0;  // 0 .. 1
  double sun_azimuth_rad = std::numeric_limits<double>::quiet_NaN();
  double sun_elevation_rad = std::numeric_limits<double>::quiet_NaN();
  double weight_wind = 1, weight_turbulence = 1, weight_sun = 1;  // 0 .. 1
  // The windy membership itself, used when the speed is not known (the hover tilt's,
  // WindyFromTilt); NaN: none.
  double windy = std::numeric_limits<double>::quiet_NaN();
};

// Every input's domain, the first violation named (NaN is "not known" where allowed).
Status ValidateHeadingInputs(const HeadingInputs& inputs);

// What the cameras see: their pitch below the horizon (the rig's θc, negative down), half the
// diagonal field of view, and the shadow's size at the height it matters (the survey's).
struct HeadingView {
  double camera_pitch_rad = DegToRad(-60);
  double half_fov_rad = DegToRad(25);
  double height_m = 12;
  double shadow_radius_m = 2;  // an RMAX is 3.6 m long
};

struct HeadingChoice {
  double heading_rad = 0;  // (−π, π]
  double score = 0;        // the rules' product at it
  double into_wind = 1;    // memberships at it
  double shadow_out = 1;
  double wind_importance = 0;  // max(w_wind · windy, w_turbulence · turbulent)
};

Expected<HeadingChoice> OptimiseHeading(const HeadingInputs& inputs, const HeadingView& view,
                                        double preferred_heading_rad);

// The wind from a steady hover's attitude: the body's up axis leans toward where the wind comes
// from. from_rad: NED azimuth; tilt_rad: the lean. nullopt below 0.2° (no direction in it).
struct HoverWind {
  double from_rad = 0;
  double tilt_rad = 0;
};
std::optional<HoverWind> WindFromHoverTilt(const EulerAngles& mean_attitude);

// The windy membership of a hover tilt (1° → 0, 4° → 1): the input R2 takes when the speed is
// not known.
double WindyFromTilt(double tilt_rad);

}  // namespace palace::mission
