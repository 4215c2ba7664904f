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

namespace {

// The views this camera saw, in OpenCV's form; view_of[k]: the index of the k-th seen view.
struct SeenViews {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<int> view_of;
};

SeenViews CollectSeenViews(const std::vector<const std::vector<Eigen::Vector2d>*>& per_view_px,
                           const std::vector<Eigen::Vector3d>& board_points) {
  SeenViews seen;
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
    seen.object_points.push_back(board_cv);
    seen.image_points.push_back(std::move(pts));
    seen.view_of.push_back(static_cast<int>(i));
  }
  return seen;
}

// Zhang-style closed-form focal length from the views' homographies, centre at the image
// centre.
Expected<cv::Mat> InitialCameraMatrix(const SeenViews& seen, camera::ImageSize size,
                                      const std::string& camera_name) {
  cv::Mat K;
  try {
    K = cv::initCameraMatrix2D(seen.object_points, seen.image_points,
                               cv::Size(size.width_px, size.height_px), 1.0);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: initial intrinsics failed: " + e.what());
  }
  const double f0 = K.at<double>(0, 0);
  if (!(f0 > 0) || !std::isfinite(f0)) {
    return MakeError(ErrorCode::kNumericalFailure,
                     camera_name + " camera: no initial focal length (degenerate board poses?)");
  }
  return K;
}

// Each seen view's board pose by PnP through K; refused when the boards are all (nearly)
// parallel to each other: focal length then trades off against distance and the calibration
// is not determined.
Status InitialBoardPoses(const SeenViews& seen, const cv::Mat& K, const std::string& camera_name,
                         std::vector<std::array<double, 6>>* poses) {
  poses->assign(seen.object_points.size(), {});
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t k = 0; k < seen.object_points.size(); ++k) {
    cv::Mat rvec, tvec;
    bool ok = false;
    try {
      ok = cv::solvePnP(seen.object_points[k], seen.image_points[k], K, cv::noArray(), rvec, tvec,
                        false, cv::SOLVEPNP_ITERATIVE);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok || tvec.at<double>(2) <= 0) {
      return MakeError(
          ErrorCode::kNumericalFailure,
          camera_name + " camera: no board pose for view " + std::to_string(seen.view_of[k]));
    }
    for (int j = 0; j < 3; ++j) {
      (*poses)[k][static_cast<std::size_t>(j)] = rvec.at<double>(j);
      (*poses)[k][static_cast<std::size_t>(j + 3)] = tvec.at<double>(j);
    }
    const RigidTransform T = PoseFromArray((*poses)[k].data());
    normals.push_back(T.R.col(2));
    normal_sum += T.R.col(2);
  }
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
  return Status::Ok();
}

// Tsai refinement over this camera's views: tsai = (fx, fy, cx, cy, κ) and the poses in place.
Status RefineTsai(const std::vector<const std::vector<Eigen::Vector2d>*>& per_view_px,
                  const std::vector<Eigen::Vector3d>& board_points, const SeenViews& seen,
                  int threads, const std::string& camera_name, double tsai[5],
                  std::vector<std::array<double, 6>>* poses) {
  ceres::Problem problem;
  for (std::size_t k = 0; k < seen.object_points.size(); ++k) {
    const auto& pts = *per_view_px[static_cast<std::size_t>(seen.view_of[k])];
    for (std::size_t j = 0; j < pts.size(); ++j) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TsaiFeatureCost, 2, 5, 6>(
                                   new TsaiFeatureCost(pts[j], board_points[j])),
                               new ceres::HuberLoss(1.0), tsai, (*poses)[k].data());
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
  return Status::Ok();
}

}  // namespace

Expected<CameraInitialization> InitializeCamera(
    const std::vector<const std::vector<Eigen::Vector2d>*>& per_view_px,
    const std::vector<Eigen::Vector3d>& board_points, camera::ImageSize size, int threads,
    const std::string& camera_name) {
  const SeenViews seen = CollectSeenViews(per_view_px, board_points);
  if (seen.object_points.size() < 3) {
    return MakeError(ErrorCode::kInsufficientData,
                     camera_name + " camera: the board was found in " +
                         std::to_string(seen.object_points.size()) +
                         " image(s); at least 3 are needed to calibrate");
  }
  auto K = InitialCameraMatrix(seen, size, camera_name);
  if (!K) return K.error();
  std::vector<std::array<double, 6>> poses;
  PALACE_RETURN_IF_ERROR(InitialBoardPoses(seen, *K, camera_name, &poses));
  double tsai[5] = {K->at<double>(0, 0), K->at<double>(1, 1), K->at<double>(0, 2),
                    K->at<double>(1, 2), 0.0};
  PALACE_RETURN_IF_ERROR(
      RefineTsai(per_view_px, board_points, seen, threads, camera_name, tsai, &poses));

  CameraInitialization init;
  init.T_camera_from_board.assign(per_view_px.size(), std::nullopt);
  init.tsai.fx_px = tsai[0];
  init.tsai.fy_px = tsai[1];
  init.tsai.cx_px = tsai[2];
  init.tsai.cy_px = tsai[3];
  init.tsai.kappa = tsai[4];
  init.tsai.size = size;
  // The Tsai fit's RMS over the seen views.
  double sum_sq = 0;
  int n = 0;
  for (std::size_t k = 0; k < seen.object_points.size(); ++k) {
    const RigidTransform T = PoseFromArray(poses[k].data());
    init.T_camera_from_board[static_cast<std::size_t>(seen.view_of[k])] = T;
    camera::TsaiModel posed = init.tsai;
    posed.T_camera_from_world = T;
    const auto& pts = *per_view_px[static_cast<std::size_t>(seen.view_of[k])];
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
