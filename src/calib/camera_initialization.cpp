#include "camera_initialization.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <string>

#include "calibration_costs.hpp"

namespace palace::calib::internal {

void PoseToArray(const RigidTransform& T, double* pose6) {
  const Eigen::Matrix<double, 3, 3, Eigen::ColMajor> R = T.R;
  ceres::RotationMatrixToAngleAxis(R.data(), pose6);
  pose6[3] = T.t.x();
  pose6[4] = T.t.y();
  pose6[5] = T.t.z();
}

RigidTransform PoseFromArray(const double* pose6) {
  RigidTransform T;
  Eigen::Matrix<double, 3, 3, Eigen::ColMajor> R;
  ceres::AngleAxisToRotationMatrix(pose6, R.data());
  T.R = R;
  T.t = Eigen::Vector3d(pose6[3], pose6[4], pose6[5]);
  return T;
}

Expected<CameraInitialization> InitializeCamera(
    const std::vector<const std::vector<Eigen::Vector2d>*>& per_view_px,
    const std::vector<Eigen::Vector3d>& board_points, camera::ImageSize size, int threads,
    const std::string& camera_name) {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<int> view_of;
  std::vector<cv::Point3f> board_cv;
  for (const auto& p : board_points) {
    board_cv.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
  }
  for (std::size_t i = 0; i < per_view_px.size(); ++i) {
    if (per_view_px[i] == nullptr) continue;
    std::vector<cv::Point2f> pts;
    for (const auto& q : *per_view_px[i]) {
      pts.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    }
    object_points.push_back(board_cv);
    image_points.push_back(std::move(pts));
    view_of.push_back(static_cast<int>(i));
  }
  if (object_points.size() < 3) {
    return MakeError(ErrorCode::kInsufficientData,
                     camera_name + " camera: the board was found in " +
                         std::to_string(object_points.size()) +
                         " image(s); at least 3 are needed to calibrate");
  }

  CameraInitialization init;
  init.T_camera_from_board.assign(per_view_px.size(), std::nullopt);
  cv::Mat K;
  try {
    // Zhang-style closed-form focal length from the views' homographies, centre at the
    // image centre.
    K = cv::initCameraMatrix2D(object_points, image_points, cv::Size(size.width_px, size.height_px),
                               1.0);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: initial intrinsics failed: " + e.what());
  }
  const double f0 = K.at<double>(0, 0);
  if (!(f0 > 0) || !std::isfinite(f0)) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: no initial focal length (degenerate board poses?)");
  }

  std::vector<std::array<double, 6>> poses(object_points.size());
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t k = 0; k < object_points.size(); ++k) {
    cv::Mat rvec, tvec;
    bool ok = false;
    try {
      ok = cv::solvePnP(object_points[k], image_points[k], K, cv::noArray(), rvec, tvec, false,
                        cv::SOLVEPNP_ITERATIVE);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok || tvec.at<double>(2) <= 0) {
      return MakeError(
          ErrorCode::kNumericalFailure,
          camera_name + " camera: no board pose for view " + std::to_string(view_of[k]));
    }
    for (int j = 0; j < 3; ++j) {
      poses[k][static_cast<std::size_t>(j)] = rvec.at<double>(j);
      poses[k][static_cast<std::size_t>(j + 3)] = tvec.at<double>(j);
    }
    const RigidTransform T = PoseFromArray(poses[k].data());
    normals.push_back(T.R.col(2));
    normal_sum += T.R.col(2);
  }
  // Boards all (nearly) parallel to each other: focal length trades off against distance and
  // the calibration is not determined.
  const Eigen::Vector3d mean_normal = normal_sum.normalized();
  double spread_rad = 0;
  for (const auto& n : normals) {
    spread_rad = std::max(spread_rad, std::acos(std::clamp(n.dot(mean_normal), -1.0, 1.0)));
  }
  if (spread_rad < DegToRad(3.0)) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: degenerate board poses: every board is within " +
                         std::to_string(RadToDeg(spread_rad)) +
                         " deg of the same orientation; tilt the board in different directions "
                         "(thesis §2.1.1 step 1)");
  }

  // Tsai refinement over this camera's views.
  double tsai[5] = {f0, K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), 0.0};
  ceres::Problem problem;
  for (std::size_t k = 0; k < object_points.size(); ++k) {
    const auto& pts = *per_view_px[static_cast<std::size_t>(view_of[k])];
    for (std::size_t j = 0; j < pts.size(); ++j) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TsaiFeatureCost, 2, 5, 6>(
                                   new TsaiFeatureCost(pts[j], board_points[j])),
                               new ceres::HuberLoss(1.0), tsai, poses[k].data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 100;
  options.num_threads = threads;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: Tsai fit failed: " + summary.message);
  }

  init.tsai.fx_px = tsai[0];
  init.tsai.fy_px = tsai[1];
  init.tsai.cx_px = tsai[2];
  init.tsai.cy_px = tsai[3];
  init.tsai.kappa = tsai[4];
  init.tsai.size = size;
  double sum_sq = 0;
  int n = 0;
  for (std::size_t k = 0; k < object_points.size(); ++k) {
    const RigidTransform T = PoseFromArray(poses[k].data());
    init.T_camera_from_board[static_cast<std::size_t>(view_of[k])] = T;
    camera::TsaiModel posed = init.tsai;
    posed.T_camera_from_world = T;
    const auto& pts = *per_view_px[static_cast<std::size_t>(view_of[k])];
    for (std::size_t j = 0; j < pts.size(); ++j) {
      Eigen::Vector2d q;
      if (posed.Project(board_points[j], &q)) {
        sum_sq += (q - pts[j]).squaredNorm();
        ++n;
      }
    }
  }
  init.tsai_rms_px = n > 0 ? std::sqrt(sum_sq / n) : std::numeric_limits<double>::quiet_NaN();
  return init;
}

}  // namespace palace::calib::internal
