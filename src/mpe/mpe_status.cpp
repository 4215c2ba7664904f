#include "palace/mpe/mpe_status.hpp"

namespace palace::mpe {

const char* ToString(MpeStatus status) {
  switch (status) {
    case MpeStatus::kOk:
      return "ok";
    case MpeStatus::kNoLandingPoint:
      return "no landing point";
    case MpeStatus::kBadAttitude:
      return "bad attitude";
    case MpeStatus::kBadRange:
      return "bad range";
    case MpeStatus::kBadPixel:
      return "bad pixel";
    case MpeStatus::kLaserMissesGround:
      return "laser misses ground";
    case MpeStatus::kRayMissesGround:
      return "ray misses ground";
    case MpeStatus::kBadPosition:
      return "bad position";
    case MpeStatus::kAttitudeUnavailable:
      return "attitude unavailable";
    case MpeStatus::kRangeUnavailable:
      return "range unavailable";
    case MpeStatus::kLaserOffLandingPlane:
      return "laser off the landing plane";
  }
  return "unknown";
}

}  // namespace palace::mpe
