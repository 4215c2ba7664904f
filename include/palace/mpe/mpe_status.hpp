// Why a monocular position estimate is not usable: every refusal of palace::mpe is one of these,
// carried in the estimate instead of a silent jump in the output (docs/mpe.md, "Failure modes").
#pragma once

#include <cstdint>

namespace palace::mpe {

enum class MpeStatus : std::uint8_t {
  kOk,
  kNoLandingPoint,        // Estimate() before InitialiseLandingPoint()
  kBadAttitude,           // roll, pitch or yaw not finite
  kBadRange,              // laser range not finite or outside [min_range_m, max_range_m]
  kBadPixel,              // pixel not finite, outside the image, or not unprojectable
  kLaserMissesGround,     // the laser points less than min_depression below the horizon, or the
                          // height it gives is below min_height_m
  kRayMissesGround,       // the tracked pixel's ray points less than min_depression below the
                          // horizon: it does not meet the laser spot's ground plane usefully
  kBadPosition,           // a non-finite vehicle position given to InitialiseLandingPoint()
  kAttitudeUnavailable,   // no attitude at the exposure time (MpeEstimate::attitude_query says why)
  kRangeUnavailable,      // no laser range at the exposure time (MpeEstimate::range_query)
  kLaserOffLandingPlane,  // the laser gate: the spot is too far from the feature on the ground,
                          // or its height too far from the expected one (a car roof beside the
                          // site): assumption 2 does not hold for this image
};

// Short lower-case name, for logs and test output ("ray misses ground").
const char* ToString(MpeStatus status);

}  // namespace palace::mpe
