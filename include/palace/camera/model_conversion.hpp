// Conversions between camera models (thesis §2.1.1 steps 3–5: Tsai → CAHVOR).
#pragma once

#include "palace/camera/cahvor_model.hpp"
#include "palace/camera/tsai_model.hpp"
#include "palace/core/expected.hpp"

namespace palace::camera {

struct TsaiToCahvorResult {
  CahvorModel model;
  // Largest disagreement between the two models' projections over the image, pixels.
  // C, A, H, V are exact; only Tsai's distortion (a function of the distorted radius) and
  // CAHVOR's (a function of the undistorted angle) differ in form, so R is a least-squares
  // fit, weighted in pixels, over radii out to the image corners.
  double max_error_px = 0;
};

// The CAHVOR model of a Tsai camera, in the Tsai model's world frame: C = camera centre,
// A = optical axis, H, V from fx, fy, skew, cx, cy; O = A; R fitted to κ.
// Needs the image size (the fit region). Fails when κ folds the image inside its corners.
Expected<TsaiToCahvorResult> TsaiToCahvor(const TsaiModel& tsai);

// CAHVOR → CAHV, dropping O and R. Fails unless the distortion is negligible: at most
// max_error_px of change anywhere in the image (needs the image size).
Expected<CahvModel> CahvorToCahv(const CahvorModel& model, double max_error_px = 1e-3);

}  // namespace palace::camera
