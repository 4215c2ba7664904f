// The truth grid under what a rendered camera sees (thesis §4.1.3's judging of SLAD).
#pragma once

#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/world.hpp"

namespace palace::eval {

// The square truth grid covering every finite point of a CV_32FC3 NED point image plus
// margin_m (sim::GridCoveringPoints, at most max_size_m a side), then shrunk to the world's
// smaller ground side and moved onto the ground: sim::ComputeLandingTruth refuses a grid that
// leaves the ground, and a view that reaches past the ground's edge (or sees sky) would
// otherwise give no truth at all. Fails, as GridCoveringPoints, when no point is finite.
Expected<sim::TruthGrid> TruthGridFor(const sim::World& world, const cv::Mat& point_ned,
                                      double cell_m, double margin_m, double max_size_m);

}  // namespace palace::eval
