// The calibration's outputs for people and scripts: report.json and a residual-vector PNG.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "palace/calib/image_set.hpp"
#include "palace/calib/stereo_calibration.hpp"
#include "palace/core/expected.hpp"

namespace palace::calib {

// report.json. Keys (a contract for scripts): rms_px, rms_left_px, rms_right_px, per_image
// (per view: left, right, left_found, right_found, rms_left_px, rms_right_px, notes),
// outliers_dropped, outliers, baseline_m, baseline_sigma_m, focal_length_px and
// principal_point_px per camera, cameras.{left,right} (CAHVOR intrinsics, 1-σ, Tsai model),
// T_left_from_right, board, image_size, solver; and plausible / implausible, the reasons
// ImplausibleCalibration gave (calibration_checks.hpp), empty when it holds.
std::string CalibrationReportJson(const StereoCalibrationResult& result,
                                  const StereoObservations& observations,
                                  const std::vector<ViewNotes>& notes,
                                  const std::vector<std::string>& implausible = {});

// Residual vectors of both cameras side by side (left | right), each panel the image's size,
// vectors scaled up by a factor chosen so they can be seen and printed on the panel; outliers
// as red crosses. 8-bit BGR.
cv::Mat DrawResidualVectors(const StereoCalibrationResult& result,
                            const StereoObservations& observations);

}  // namespace palace::calib
