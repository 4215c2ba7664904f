// Whether a camera sees a point of the world: what a stereo pair can range at all.
#pragma once

#include <Eigen/Core>

#include "palace/camera/cahvor_model.hpp"
#include "palace/camera/image_size.hpp"
#include "palace/sim/rangefinder.hpp"

namespace palace::eval {

// A surface this much nearer than the point along the camera's ray hides it; the point's own
// surface (hit at its distance, to rounding and the truth grid's height steps) does not.
inline constexpr double kHiddenToleranceM = 0.05;

// Is the pixel q border_px or more inside the image (pixel centres at integers)?
bool InsideImage(const Eigen::Vector2d& q_px, const camera::ImageSize& size, double border_px);

// Does the camera (a posed model: inertial NED) see p_ned_m unhidden, border_px inside its
// image? Exact: one ray cast into the world from the camera centre.
bool SeesPoint(const camera::CahvorModel& camera, const sim::WorldRayCaster& caster,
               const Eigen::Vector3d& p_ned_m, double border_px);

// The stereo's dead border in full-resolution pixels: stereo ranges no closer to an image's
// border than 2 pixels plus half its widest window (the matcher's or the refinement's), at
// the pyramid level it matches on.
double StereoBorderPx(int widest_window_px, int pyramid_level);

}  // namespace palace::eval
