// The roomiest truth-safe site whose whole footprint a stereo pair sees: whether a correct
// "no safe site" was possible, and how much room the best answer had.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::eval {

struct VisibleSafeSite {
  int row = 0, col = 0;                                    // its truth cell
  Eigen::Vector3d centre_ned_m = Eigen::Vector3d::Zero();  // on the cell's surface
  double clearance_m = 0;                                  // the truth's distance to hazard there
};

// The truth-safe cell with the most clearance whose whole footprint the stereo pair sees, or
// none. Stereo ranges only what both cameras see, and no closer to an image's border than
// border_px (StereoBorderPx), so the footprint's centre and 8 points of its rim (radius
// base / 2, at the cell's surface height) must project into both images border_px clear of
// their borders, unhidden in both (exact ray casts, SeesPoint), and the centre's pixel in the
// left image must show a safe cell in `image` (the truth seen through the left camera:
// sim::LandingTruthInImage of its rendered points). Every stride-th cell in both directions
// is tried (from stride / 2), the roomiest first; ties go to the lower row-major index.
// Errors: stride < 1, border_px negative or not finite, truth maps that are not the
// grid's, or an image truth not of the left camera's size.
Expected<std::optional<VisibleSafeSite>> BestVisibleSafeSite(const sim::LandingTruth& truth,
                                                             const sim::ImageLandingTruth& image,
                                                             const sim::PosedRig& rig,
                                                             const sim::WorldRayCaster& caster,
                                                             int stride, double border_px);

}  // namespace palace::eval
