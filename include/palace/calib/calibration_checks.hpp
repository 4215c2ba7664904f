// Is a stereo calibration fit to fly with? A solver can converge on views that do not belong
// together (left and right images of different exposures) and report a "result" — rms 14 px,
// a focal length under a pixel, a 17 m baseline — whose models the project's own reader then
// refuses. These checks turn such a result into a failure with reasons, and make sure every
// model that is written can be read back.
#pragma once

#include <string>
#include <vector>

#include "palace/calib/stereo_calibration.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/core/expected.hpp"

namespace palace::calib {

// What a calibration of real or rendered board images can plausibly give; every limit is far
// outside what a working rig calibrates to (docs/calibration.md gives the measured figures:
// 0.03–0.3 px rms, principal points within a few per cent of the centre).
struct PlausibilityLimits {
  // Overall inlier rms; a sound calibration is well under one pixel.
  double max_rms_px = 2.0;
  // Focal lengths between 0.1 and 20 image widths: fields of view of 157° to 2.9°.
  double min_focal_widths = 0.1;
  double max_focal_widths = 20.0;
  // fy/fx (pixel aspect) within [1/1.5, 1.5].
  double max_focal_aspect = 1.5;
  // (The principal point must lie inside the image: no parameter.)
  // The baseline: at least 1 mm, at most 25 board diagonals (both cameras saw the same board
  // in every stereo view, so they cannot stand farther apart than a few board sizes times
  // the board's distance, and a board far beyond 25 of its own sizes is too small to use).
  double min_baseline_m = 1e-3;
  double max_baseline_board_diagonals = 25.0;
  // The cameras' optical axes within 45° of each other (a stereo rig looks one way).
  double max_axis_angle_deg = 45.0;
};

// The reasons a result is implausible for its observations (image size, board); empty when
// every limit holds.
std::vector<std::string> ImplausibleCalibration(const StereoCalibrationResult& result,
                                                const StereoObservations& observations,
                                                const PlausibilityLimits& limits = {});

// Writes a model and reads it back with palace's own reader; a model the reader refuses is
// removed again and the error says why. Nothing unreadable is ever left behind.
Status WriteCheckedCameraModel(const camera::CameraModel& model, const std::string& path);

}  // namespace palace::calib
