// The landing procedure's flat-ground geometry (thesis §3.3 step 1 and 5(d), eqs. 2.8,
// 3.1–3.5): plain functions for the mission manager, for a camera pitched by θc (< 0 down,
// eq. 2.9) at the body origin over locally flat ground.
//
// Two printing slips of the thesis are resolved here, and the tests check both readings:
//   * eq. 3.1 says "aircraft roll and pitch θ, φ": the camera depression changes with pitch,
//     so its cos(π/2 + θc + φ) uses pitch and cos θ uses roll — the reverse of eq. 2.11's
//     letters. The exact height (HeightAboveLaserSpot, eq. 2.13) differs from eq. 3.1 only by
//     a factor cos(roll) on the pitch term, so both agree when roll or pitch is zero.
//   * eqs. 3.2 and 3.3 pair sin ψ with the northing x: with ψ from north (eq. 2.11) the view
//     is displaced by cos ψ north and sin ψ east, so the printed equations hold with x easting.
//     ViewpointNorthEast uses NED (x north, y east).
#pragma once

#include <Eigen/Core>

namespace palace::mpe {

// Eq. 2.8: a pinhole's focal length in pixels from the image width and the horizontal field
// of view (radians): F = (W / 2) / tan(α_fov / 2).
double FocalLengthFromFov(double width_px, double fov_rad);

// Eq. 3.1: the height above locally flat ground from the laser range R along the optical
// axis, H = R cos(π/2 + θc + pitch) cos(roll). The camera at the body origin; exact for
// zero roll or zero pitch (see above), within R sin|pitch| cos θc (1 − cos roll) otherwise.
double HeightAboveGroundEq31(double range_m, double camera_pitch_rad, double roll_rad,
                             double pitch_rad);

// Eqs. 3.2, 3.3: the waypoint (north, east, metres) from which a level vehicle at height H,
// heading ψ, sees the site (north, east) at its image centre: it stands back by
// H tan(π/2 + θc) against its heading. x_n = x − H cos ψ tan(π/2 + θc),
// y_n = y − H sin ψ tan(π/2 + θc) (NED; see the header comment for the printed sin/cos).
Eigen::Vector2d ViewpointNorthEast(const Eigen::Vector2d& site_north_east_m, double height_m,
                                   double yaw_rad, double camera_pitch_rad);

// The ground a level camera at height H sees (§3.3 step 5(d), Fig. 3.10), metres.
struct GroundFootprint {
  // Eq. 3.4 as printed: w = 2H tan(α_h / 2) cos(π/2 + θc − α_v / 2), the surveying step's
  // width. It is not the width of either edge: 9 % below the exact width straight down, 9 %
  // above the near edge's at θc = −60° (docs/mpe.md); the mission manager may prefer
  // near_width_m, the narrowest strip seen, for a guaranteed overlap.
  double width_m = 0;
  // Eq. 3.5: l = H [tan(π/2 + θc + α_v / 2) − tan(π/2 + θc − α_v / 2)], the ground length
  // from the image's bottom (near) edge to its top (far) edge. Exact for a pinhole. Infinite
  // when the top edge reaches the horizon (θc + α_v / 2 ≥ 0).
  double length_m = 0;
  // The exact pinhole widths of the ground trapezium at the near (bottom) and far (top) edges:
  // 2H tan(α_h / 2) / (± tan(α_v / 2) cos θc − sin θc), the edge's depth along the optical axis
  // times the image's width at unit depth. The far width is infinite at the horizon.
  double near_width_m = 0;
  double far_width_m = 0;
};

// The footprint of a camera pitched by θc at height H with horizontal and vertical fields of
// view α_h, α_v (radians, full angles).
GroundFootprint ViewFootprint(double height_m, double camera_pitch_rad, double hfov_rad,
                              double vfov_rad);

}  // namespace palace::mpe
