#include "palace/calib/calibration_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>

namespace palace::calib {
namespace {

[[gnu::format(printf, 1, 2)]] std::string CheckText(const char* format, ...) {
  char text[256];
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  return text;
}

void CheckCameraPlausible(const char* name, const CameraResult& camera,
                          const camera::ImageSize& size, const PlausibilityLimits& limits,
                          std::vector<std::string>* reasons) {
  const camera::CahvorIntrinsics& in = camera.intrinsics;
  const double w = size.width_px, h = size.height_px;
  const double lo = limits.min_focal_widths * w, hi = limits.max_focal_widths * w;
  for (auto [f, axis] : {std::pair{in.fx_px, "fx"}, std::pair{in.fy_px, "fy"}}) {
    if (!std::isfinite(f) || f < lo || f > hi)
      reasons->push_back(
          std::string(name) + " " + axis +
          CheckText(" %.4g px is outside %.4g..%.4g px (0.1 to 20 image widths)", f, lo, hi));
  }
  const double aspect = in.fy_px / in.fx_px;
  if (std::isfinite(aspect) && aspect > 0 &&
      (aspect > limits.max_focal_aspect || aspect < 1 / limits.max_focal_aspect))
    reasons->push_back(std::string(name) + CheckText(" fy/fx %.4g is beyond 1/%.3g..%.3g", aspect,
                                                     limits.max_focal_aspect,
                                                     limits.max_focal_aspect));
  if (!(in.cx_px >= 0 && in.cx_px <= w && in.cy_px >= 0 && in.cy_px <= h))
    reasons->push_back(std::string(name) +
                       CheckText(" principal point (%.4g, %.4g) px", in.cx_px, in.cy_px) +
                       " is outside the " + std::to_string(size.width_px) + "x" +
                       std::to_string(size.height_px) + " image");
}

}  // namespace

std::vector<std::string> ImplausibleCalibration(const StereoCalibrationResult& result,
                                                const StereoObservations& observations,
                                                const PlausibilityLimits& limits) {
  std::vector<std::string> reasons;
  if (!(result.rms_px <= limits.max_rms_px))
    reasons.push_back(
        CheckText("rms %.4g px is above %.3g px: the views do not fit one rig "
                  "(are the left and right images the same exposures, in order?)",
                  result.rms_px, limits.max_rms_px));
  CheckCameraPlausible("left", result.left_camera, observations.size, limits, &reasons);
  CheckCameraPlausible("right", result.right_camera, observations.size, limits, &reasons);
  const BoardSpec& b = observations.board;
  const double diagonal_m =
      b.spacing_m * std::hypot(std::max(b.cols - 1, 1), std::max(b.rows - 1, 1));
  const double max_baseline_m = limits.max_baseline_board_diagonals * diagonal_m;
  if (!(result.baseline_m >= limits.min_baseline_m && result.baseline_m <= max_baseline_m))
    reasons.push_back(
        CheckText("baseline %.4g m is outside %.3g..%.3g m (1 mm to 25 board diagonals)",
                  result.baseline_m, limits.min_baseline_m, max_baseline_m));
  const double cos_axes = result.left.A().dot(result.right.A());
  const double axis_deg = std::acos(std::clamp(cos_axes, -1.0, 1.0)) * 180.0 / kPi;
  if (!(axis_deg <= limits.max_axis_angle_deg))
    reasons.push_back(CheckText("the optical axes are %.3g deg apart, more than %.3g deg", axis_deg,
                                limits.max_axis_angle_deg));
  for (auto [model, name] : {std::pair{&result.left, "left"}, std::pair{&result.right, "right"}}) {
    if (Status s = camera::ValidateModel(*model); !s)
      reasons.push_back(std::string(name) + " model is invalid: " + s.error().message);
  }
  return reasons;
}

Status WriteCheckedCameraModel(const camera::CameraModel& model, const std::string& path) {
  if (Status s = camera::ValidateModel(model); !s) return s.error().WithContext(path);
  if (Status s = camera::WriteCameraModel(model, path); !s) return s;
  if (auto back = camera::ReadCameraModel(path); !back) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return MakeError(ErrorCode::kNumericalFailure,
                     path + ": not written, palace's reader refuses it: " + back.error().message);
  }
  return Status::Ok();
}

}  // namespace palace::calib
