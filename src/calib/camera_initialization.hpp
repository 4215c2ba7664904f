// Stage 1 of the calibration, one camera at a time (internal to src/calib): initial
// intrinsics, a pose per view, and a Tsai model (thesis §2.1.1 step 3).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "palace/camera/image_size.hpp"
#include "palace/camera/tsai_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::calib::internal {

struct CameraInitialization {
  camera::TsaiModel tsai;  // intrinsics only; pose left at identity
  double tsai_rms_px = 0;
  std::vector<std::optional<RigidTransform>> T_camera_from_board;  // per view; empty if unseen
};

// per_view_px[i] is the features seen in view i, or nullptr. camera_name names the camera
// in messages ("left"). Fails with kInsufficientData below 3 views and kNumericalFailure for
// degenerate (all nearly parallel) board poses.
Expected<CameraInitialization> InitializeCamera(
    const std::vector<const std::vector<Eigen::Vector2d>*>& per_view_px,
    const std::vector<Eigen::Vector3d>& board_points, camera::ImageSize size, int threads,
    const std::string& camera_name);

// 6-vector (angle-axis, translation) ↔ RigidTransform.
void PoseToArray(const RigidTransform& T, double* pose6);
RigidTransform PoseFromArray(const double* pose6);

}  // namespace palace::calib::internal
