#include "palace/mpe/sample_history.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace palace::mpe {

Status SampleHistoryOptions::Validate() const {
  if (capacity < 2 || capacity > (1 << 20))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "sample history: capacity must be in [2, 1048576], got " + std::to_string(capacity));
  if (window_us <= 0 || max_gap_us <= 0 || max_extrapolation_us < 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "sample history: window_us and max_gap_us must be > 0, "
                     "max_extrapolation_us >= 0");
  return Status::Ok();
}

const char* ToString(SampleInsert insert) {
  switch (insert) {
    case SampleInsert::kAccepted:
      return "accepted";
    case SampleInsert::kOutOfOrder:
      return "out of order";
    case SampleInsert::kDuplicate:
      return "duplicate";
    case SampleInsert::kStale:
      return "stale";
    case SampleInsert::kInvalid:
      return "invalid";
  }
  return "unknown";
}

const char* ToString(SampleQuery query) {
  switch (query) {
    case SampleQuery::kInterpolated:
      return "interpolated";
    case SampleQuery::kExtrapolated:
      return "extrapolated";
    case SampleQuery::kEmpty:
      return "empty";
    case SampleQuery::kNotYetAvailable:
      return "not yet available";
    case SampleQuery::kTooOld:
      return "too old";
    case SampleQuery::kGap:
      return "gap";
  }
  return "unknown";
}

namespace {

// E(φ, θ, ψ) of eq. 2.11 as a quaternion: Rz(ψ) Ry(θ) Rx(φ).
Eigen::Quaterniond QuaternionInertialFromBody(const EulerAngles& a) {
  return Eigen::AngleAxisd(a.yaw_rad, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(a.pitch_rad, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(a.roll_rad, Eigen::Vector3d::UnitX());
}

}  // namespace

bool AttitudeTraits::IsValid(const EulerAngles& a) {
  return std::isfinite(a.roll_rad) && std::isfinite(a.pitch_rad) && std::isfinite(a.yaw_rad);
}

EulerAngles AttitudeTraits::Interpolate(const EulerAngles& a, const EulerAngles& b, double f) {
  // Eigen's slerp takes the shorter arc (it flips b's sign when qa·qb < 0).
  const Eigen::Quaterniond q =
      QuaternionInertialFromBody(a).slerp(f, QuaternionInertialFromBody(b));
  return EulerFromRInertialFromBody(q.toRotationMatrix());
}

bool RangeTraits::IsValid(double range_m) {
  return std::isfinite(range_m) && range_m >= 0;
}

}  // namespace palace::mpe
