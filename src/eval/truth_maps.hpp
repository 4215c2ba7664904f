// Internal: the checks every eval function makes of a LandingTruth it is given.
#pragma once

#include "palace/core/expected.hpp"
#include "palace/sim/landing_truth.hpp"

namespace palace::eval {

// The truth's maps are its grid's: safe CV_8UC1, distance to hazard and height CV_32FC1,
// all grid.cells() square. (sim::ComputeLandingTruth's always are; a hand-made one may not be,
// and every lookup here indexes them unchecked.)
Status CheckTruthMaps(const sim::LandingTruth& truth);

}  // namespace palace::eval
