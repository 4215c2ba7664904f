// Stereo calibration: board observations → CAHVOR models of both cameras (thesis §2.1.1).
//
// The thesis's JPL procedure fits a Tsai model, back-projects the dots and fits CAHVOR to
// the result (steps 3–5). We keep its stages but make the last one a single least-squares
// problem (Ceres) over everything at once, as mature tools (mrcal, OpenCV's stereoCalibrate)
// do:
//   1. per camera: Zhang-style initial intrinsics, a pose per view (PnP), then a Tsai model
//      (f, cx, cy, κ; Table 2.1) refined over all that camera's views;
//   2. Tsai → CAHVOR intrinsics; the right camera's pose relative to the left from the views
//      both cameras saw;
//   3. one Ceres problem over both cameras' CAHVOR intrinsics, every board pose and the
//      stereo extrinsics, with a robust loss; then outliers beyond a k-σ gate are dropped and
//      the problem is solved again without the robust loss;
//   4. for dot boards, the perspective bias of dot centroids (the centroid of an ellipse is
//      not the image of the circle's centre) is removed with the fitted model and step 3 is
//      repeated.
// Output models are in the rig frame, the left camera's camera frame (docs/conventions.md):
// the left model has C = 0, the right model's C is the baseline vector.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "palace/calib/board.hpp"
#include "palace/camera/cahvor_model.hpp"
#include "palace/camera/tsai_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::calib {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class CameraSide { kLeft = 0, kRight = 1 };

// One stereo view of the board: the features found in each image, or nothing where the
// board was not found in that image.
struct StereoView {
  std::string left_name;
  std::string right_name;
  std::optional<std::vector<Eigen::Vector2d>> left_px;
  std::optional<std::vector<Eigen::Vector2d>> right_px;
};

struct StereoObservations {
  BoardSpec board;
  camera::ImageSize size;  // both cameras' images have this size
  std::vector<StereoView> views;
};

struct CalibrationOptions {
  // Which CAHVOR terms are free. R0 duplicates the focal lengths when both are free, so it
  // stays 0; O = A unless fit_optical_axis (then α, β are free: 2 more parameters whose
  // estimate needs views near every image corner).
  bool fit_r1 = true;
  bool fit_r2 = true;
  bool fit_optical_axis = false;
  // Observations with a residual above outlier_sigmas × the robust residual σ (and above
  // min_outlier_px) are dropped after the robust solve.
  double outlier_sigmas = 5.0;
  double min_outlier_px = 0.5;
  // Views in which both cameras saw the board: at least this many are needed.
  int min_stereo_views = 3;
  // Rounds of dot-centroid perspective-bias correction (dot boards only).
  int bias_correction_rounds = 2;
  int max_iterations = 200;
  int threads = 0;  // 0 = hardware concurrency
};

// One residual: the observed feature minus the model's projection, pixels.
struct Residual {
  int view = 0;
  CameraSide camera = CameraSide::kLeft;
  int feature = 0;
  Eigen::Vector2d observed_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();
  bool outlier = false;
};

struct ViewResult {
  bool used_left = false;
  bool used_right = false;
  double rms_left_px = 0;  // 0 where unused
  double rms_right_px = 0;
  RigidTransform T_left_from_board;
};

struct CameraResult {
  camera::CahvorIntrinsics intrinsics;
  // 1-σ uncertainty of fx, fy, cx, cy (pixels) from the solution's covariance, scaled by the
  // residual variance; NaN when the covariance could not be computed.
  Eigen::Vector4d intrinsics_sigma_px = Eigen::Vector4d::Constant(kNaN);
  camera::TsaiModel tsai;  // stage 1's Tsai model, its pose in the rig frame
  double tsai_rms_px = 0;
  double rms_px = 0;
  int observations = 0;
};

struct StereoCalibrationResult {
  camera::CahvorModel left;
  camera::CahvorModel right;
  CameraResult left_camera;
  CameraResult right_camera;
  RigidTransform T_left_from_right;  // p_left = T p_right
  double baseline_m = 0;
  double baseline_sigma_m = kNaN;
  // Root mean square of the residual vectors' lengths over the inliers of both cameras
  // (the figure OpenCV's calibrateCamera and stereoCalibrate return).
  double rms_px = 0;
  std::vector<ViewResult> views;
  std::vector<Residual> residuals;  // every observation, inliers and outliers
  int outliers_dropped = 0;
  int solver_iterations = 0;
  std::string solver_report;
};

// Calibrates a stereo pair. Errors: kInsufficientData (fewer than min_stereo_views views in
// both cameras, or a camera with too few views), kNumericalFailure (degenerate board poses:
// all boards nearly parallel, so focal length and distance cannot be told apart; or a solver
// failure), kInvalidArgument (inconsistent observations).
Expected<StereoCalibrationResult> CalibrateStereo(const StereoObservations& observations,
                                                  const CalibrationOptions& options = {});

// The pixel offset between the centroid of a dot's image and the image of its centre, for a
// dot of the board at T_camera_from_board seen through intrinsics (camera frame). Dots
// boards only; used by the bias correction and tested on its own.
Eigen::Vector2d DotCentroidBias(const camera::CahvorIntrinsics& intrinsics,
                                const RigidTransform& T_camera_from_board,
                                const Eigen::Vector3d& dot_centre_board, double dot_radius_m);

}  // namespace palace::calib
