#include "palace/calib/stereo_calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <thread>

#include "calibration_costs.hpp"
#include "camera_initialization.hpp"
#include "palace/camera/model_conversion.hpp"

namespace palace::calib {
namespace {

using internal::PoseFromArray;
using internal::PoseToArray;

// The CAHVOR intrinsics equivalent to a Tsai model (thesis §2.1.1 step 5), with R0 folded
// into the focal lengths: x_d = x_u (1 + R0 + R1 τ + R2 τ²) at focal f equals
// x_u (1 + R1' τ + R2' τ²) at focal f (1 + R0) with R' = R / (1 + R0).
Expected<camera::CahvorIntrinsics> IntrinsicsFromTsai(const camera::TsaiModel& tsai) {
  auto converted = camera::TsaiToCahvor(tsai);
  if (!converted) return converted.error();
  auto in = converted->model.ToIntrinsics();
  if (!in) return in.error();
  camera::CahvorIntrinsics k = in->first;
  const double s = 1.0 + k.r0;
  k.fx_px *= s;
  k.fy_px *= s;
  k.r1 /= s;
  k.r2 /= s;
  k.r0 = 0.0;
  k.alpha_rad = 0.0;
  k.beta_rad = 0.0;
  return k;
}

// Mean of rigid transforms: chordal mean of the rotations (sign-aligned quaternions), mean of
// the translations.
RigidTransform MeanTransform(const std::vector<RigidTransform>& Ts) {
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  const Eigen::Quaterniond q0(Ts.front().R);
  for (const auto& T : Ts) {
    Eigen::Quaterniond q(T.R);
    if (q.dot(q0) < 0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
    t_sum += T.t;
  }
  RigidTransform mean;
  mean.R = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  mean.t = t_sum / static_cast<double>(Ts.size());
  return mean;
}

struct Observation {
  int view;
  CameraSide camera;
  int feature;
  Eigen::Vector2d observed_px;                        // as detected
  Eigen::Vector2d bias_px = Eigen::Vector2d::Zero();  // dot-centroid perspective bias
  bool outlier = false;
};

// The parameters of the joint problem.
struct Parameters {
  std::array<double, 9> left{};
  std::array<double, 9> right{};
  std::vector<std::array<double, 6>> T_left_from_board;  // per view
  std::array<double, 6> T_right_from_left{};
};

Eigen::Vector2d Predict(const Parameters& p, const Observation& o,
                        const std::vector<Eigen::Vector3d>& board, bool* ok) {
  const Eigen::Vector3d& pb = board[static_cast<std::size_t>(o.feature)];
  double p_left[3], p_cam[3], q[2];
  const double pb_arr[3] = {pb.x(), pb.y(), pb.z()};
  internal::TransformPoint(p.T_left_from_board[static_cast<std::size_t>(o.view)].data(), pb_arr,
                           p_left);
  const double* intrinsics = p.left.data();
  if (o.camera == CameraSide::kRight) {
    internal::TransformPoint(p.T_right_from_left.data(), p_left, p_cam);
    intrinsics = p.right.data();
  } else {
    std::copy(p_left, p_left + 3, p_cam);
  }
  *ok = internal::ProjectIntrinsics(intrinsics, p_cam, q);
  return {q[0], q[1]};
}

struct SolveOutput {
  ceres::Solver::Summary summary;
  Eigen::Matrix<double, 9, 9> cov_left = Eigen::Matrix<double, 9, 9>::Constant(kNaN);
  Eigen::Matrix<double, 9, 9> cov_right = Eigen::Matrix<double, 9, 9>::Constant(kNaN);
  Eigen::Matrix<double, 6, 6> cov_extrinsics = Eigen::Matrix<double, 6, 6>::Constant(kNaN);
};

// Builds and solves the joint problem over the non-outlier observations. The dot bias is
// subtracted from each observation: the model predicts dot centres, the detector measures
// dot centroids.
SolveOutput SolveJoint(Parameters* p, const std::vector<Observation>& obs,
                       const std::vector<Eigen::Vector3d>& board, const CalibrationOptions& opt,
                       bool robust, bool covariance) {
  ceres::Problem problem;
  std::vector<int> constant;
  if (!opt.fit_optical_axis) constant.insert(constant.end(), {4, 5});
  constant.push_back(6);
  if (!opt.fit_r1) constant.push_back(7);
  if (!opt.fit_r2) constant.push_back(8);
  bool used_right = false, used_left = false;
  for (const auto& o : obs) {
    if (o.outlier) continue;
    const Eigen::Vector2d target = o.observed_px - o.bias_px;
    const Eigen::Vector3d& pb = board[static_cast<std::size_t>(o.feature)];
    double* pose = p->T_left_from_board[static_cast<std::size_t>(o.view)].data();
    ceres::LossFunction* loss = robust ? new ceres::HuberLoss(1.0) : nullptr;
    if (o.camera == CameraSide::kLeft) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<internal::LeftFeatureCost, 2, 9, 6>(
                                   new internal::LeftFeatureCost(target, pb)),
                               loss, p->left.data(), pose);
      used_left = true;
    } else {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<internal::RightFeatureCost, 2, 9, 6, 6>(
              new internal::RightFeatureCost(target, pb)),
          loss, p->right.data(), pose, p->T_right_from_left.data());
      used_right = true;
    }
  }
  if (used_left) problem.SetManifold(p->left.data(), new ceres::SubsetManifold(9, constant));
  if (used_right) problem.SetManifold(p->right.data(), new ceres::SubsetManifold(9, constant));

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = opt.max_iterations;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.num_threads = opt.threads > 0
                            ? opt.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  SolveOutput out;
  ceres::Solve(options, &problem, &out.summary);

  if (covariance && out.summary.IsSolutionUsable()) {
    ceres::Covariance::Options cov_options;
    // SPARSE_QR: the problem has no gauge freedom (the board poses live in the left camera's
    // frame), so the Jacobian has full column rank and needs no SVD.
    cov_options.algorithm_type = ceres::SPARSE_QR;
    cov_options.num_threads = options.num_threads;
    ceres::Covariance cov(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks = {
        {p->left.data(), p->left.data()},
        {p->right.data(), p->right.data()},
        {p->T_right_from_left.data(), p->T_right_from_left.data()}};
    if (cov.Compute(blocks, &problem)) {
      // Scale by the residual variance: the covariance of a least-squares fit assumes unit
      // measurement noise.
      const int dof =
          out.summary.num_residuals_reduced - out.summary.num_effective_parameters_reduced;
      const double s2 = dof > 0 ? 2.0 * out.summary.final_cost / dof : kNaN;
      Eigen::Matrix<double, 9, 9, Eigen::RowMajor> c9;
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c6;
      cov.GetCovarianceBlock(p->left.data(), p->left.data(), c9.data());
      out.cov_left = s2 * c9;
      cov.GetCovarianceBlock(p->right.data(), p->right.data(), c9.data());
      out.cov_right = s2 * c9;
      cov.GetCovarianceBlock(p->T_right_from_left.data(), p->T_right_from_left.data(), c6.data());
      out.cov_extrinsics = s2 * c6;
    }
  }
  return out;
}

// Robust σ of 2D residuals from the median of their lengths (Rayleigh: median = 1.1774 σ).
double RobustSigma(std::vector<double> norms) {
  if (norms.empty()) return 0;
  std::nth_element(norms.begin(), norms.begin() + static_cast<std::ptrdiff_t>(norms.size() / 2),
                   norms.end());
  return norms[norms.size() / 2] / 1.1774;
}

}  // namespace

Eigen::Vector2d DotCentroidBias(const camera::CahvorIntrinsics& intrinsics,
                                const RigidTransform& T_camera_from_board,
                                const Eigen::Vector3d& dot_centre_board, double dot_radius_m) {
  double in[9];
  intrinsics.ToArray(in);
  auto project = [&](const Eigen::Vector3d& p_board, Eigen::Vector2d* q) {
    const Eigen::Vector3d p = T_camera_from_board * p_board;
    double out[2];
    const bool ok = internal::ProjectIntrinsics(in, p.data(), out);
    *q = Eigen::Vector2d(out[0], out[1]);
    return ok;
  };
  Eigen::Vector2d centre;
  if (!project(dot_centre_board, &centre)) return Eigen::Vector2d::Zero();
  // Area centroid of the projected outline, a polygon of 96 points (the shoelace formula):
  // with the dot's image a few pixels across its error is far below 1e-4 px.
  constexpr int kN = 96;
  std::array<Eigen::Vector2d, kN> poly;
  for (int i = 0; i < kN; ++i) {
    const double a = 2.0 * kPi * i / kN;
    if (!project(dot_centre_board + dot_radius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0),
                 &poly[static_cast<std::size_t>(i)])) {
      return Eigen::Vector2d::Zero();
    }
  }
  double area2 = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector2d a = poly[static_cast<std::size_t>(i)] - centre;
    const Eigen::Vector2d b = poly[static_cast<std::size_t>((i + 1) % kN)] - centre;
    const double cross = a.x() * b.y() - a.y() * b.x();
    area2 += cross;
    c += cross * (a + b);
  }
  if (std::abs(area2) < 1e-300) return Eigen::Vector2d::Zero();
  return c / (3.0 * area2);
}

namespace {

using FeatureLists = std::vector<const std::vector<Eigen::Vector2d>*>;

// Every view's feature lists (nullptr: the board not found in that camera), checked: each of
// the board's size and finite; enough views seen by both cameras.
Status CollectFeatureLists(const StereoObservations& obs_in, const CalibrationOptions& opt,
                           FeatureLists* left_px, FeatureLists* right_px) {
  const std::size_t n_features = static_cast<std::size_t>(obs_in.board.feature_count());
  int stereo_views = 0;
  for (std::size_t i = 0; i < obs_in.views.size(); ++i) {
    const StereoView& v = obs_in.views[i];
    for (const auto* pts :
         {v.left_px ? &*v.left_px : nullptr, v.right_px ? &*v.right_px : nullptr}) {
      if (pts == nullptr) continue;
      if (pts->size() != n_features) {
        return MakeError(ErrorCode::kInvalidArgument,
                         "view " + std::to_string(i) + " (" + v.left_name +
                             "): " + std::to_string(pts->size()) + " features, the board has " +
                             std::to_string(n_features));
      }
      for (const auto& q : *pts) {
        if (!q.allFinite()) {
          return MakeError(ErrorCode::kInvalidArgument,
                           "view " + std::to_string(i) + ": a feature position is not finite");
        }
      }
    }
    left_px->push_back(v.left_px ? &*v.left_px : nullptr);
    right_px->push_back(v.right_px ? &*v.right_px : nullptr);
    if (v.left_px && v.right_px) ++stereo_views;
  }
  if (stereo_views < opt.min_stereo_views) {
    return MakeError(ErrorCode::kInsufficientData,
                     "the board was found in both images of " + std::to_string(stereo_views) +
                         " view(s); at least " + std::to_string(opt.min_stereo_views) +
                         " are needed");
  }
  return Status::Ok();
}

// Stage 2: CAHVOR intrinsics from Tsai; extrinsics from the views both cameras saw (a view
// one camera saw takes its board pose through the mean right-from-left transform).
Status InitialParameters(const internal::CameraInitialization& left_init,
                         const internal::CameraInitialization& right_init, int n_views,
                         Parameters* p) {
  auto left_k = IntrinsicsFromTsai(left_init.tsai);
  if (!left_k) return left_k.error().WithContext("left camera");
  auto right_k = IntrinsicsFromTsai(right_init.tsai);
  if (!right_k) return right_k.error().WithContext("right camera");
  left_k->ToArray(p->left.data());
  right_k->ToArray(p->right.data());
  std::vector<RigidTransform> right_from_left;
  for (int i = 0; i < n_views; ++i) {
    const auto& L = left_init.T_camera_from_board[static_cast<std::size_t>(i)];
    const auto& R = right_init.T_camera_from_board[static_cast<std::size_t>(i)];
    if (L && R) right_from_left.push_back(*R * L->Inverse());
  }
  const RigidTransform T_right_from_left0 = MeanTransform(right_from_left);
  PoseToArray(T_right_from_left0, p->T_right_from_left.data());
  p->T_left_from_board.resize(static_cast<std::size_t>(n_views));
  for (int i = 0; i < n_views; ++i) {
    const auto& L = left_init.T_camera_from_board[static_cast<std::size_t>(i)];
    const auto& R = right_init.T_camera_from_board[static_cast<std::size_t>(i)];
    const RigidTransform T = L ? *L : (R ? T_right_from_left0.Inverse() * *R : RigidTransform{});
    PoseToArray(T, p->T_left_from_board[static_cast<std::size_t>(i)].data());
  }
  return Status::Ok();
}

std::vector<Observation> FlattenObservations(const FeatureLists& left_px,
                                             const FeatureLists& right_px) {
  std::vector<Observation> obs;
  for (std::size_t i = 0; i < left_px.size(); ++i) {
    for (CameraSide side : {CameraSide::kLeft, CameraSide::kRight}) {
      const auto* pts = side == CameraSide::kLeft ? left_px[i] : right_px[i];
      if (pts == nullptr) continue;
      for (std::size_t j = 0; j < pts->size(); ++j) {
        obs.push_back({static_cast<int>(i), side, static_cast<int>(j), (*pts)[j]});
      }
    }
  }
  return obs;
}

// Each observation's dot-centroid bias under the current parameters (stage 4).
void UpdateDotBias(const Parameters& p, const BoardSpec& board,
                   const std::vector<Eigen::Vector3d>& board_points,
                   std::vector<Observation>* obs) {
  const double radius = 0.5 * board.dot_diameter_ratio * board.spacing_m;
  const RigidTransform T_right_from_left = PoseFromArray(p.T_right_from_left.data());
  for (auto& o : *obs) {
    const RigidTransform T_left_from_board =
        PoseFromArray(p.T_left_from_board[static_cast<std::size_t>(o.view)].data());
    const bool left = o.camera == CameraSide::kLeft;
    o.bias_px =
        DotCentroidBias(camera::CahvorIntrinsics::FromArray(left ? p.left.data() : p.right.data()),
                        left ? T_left_from_board : T_right_from_left * T_left_from_board,
                        board_points[static_cast<std::size_t>(o.feature)], radius);
  }
}

// Stage 3 (and 4): robust solve, outlier gate, clean solve; for dots, rounds of bias
// correction. The last clean solve (with covariances) and the iterations of all of them.
Expected<SolveOutput> SolveWithOutlierGate(const BoardSpec& board,
                                           const std::vector<Eigen::Vector3d>& board_points,
                                           const CalibrationOptions& opt, Parameters* p,
                                           std::vector<Observation>* obs, int* iterations) {
  const bool dots = board.type == BoardType::kDots;
  const int rounds = 1 + (dots ? std::max(0, opt.bias_correction_rounds) : 0);
  SolveOutput solved;
  for (int round = 0; round < rounds; ++round) {
    if (round > 0) UpdateDotBias(*p, board, board_points, obs);
    for (auto& o : *obs)
      o.outlier = false;
    const SolveOutput robust = SolveJoint(p, *obs, board_points, opt, true, false);
    *iterations += static_cast<int>(robust.summary.iterations.size());
    if (!robust.summary.IsSolutionUsable()) {
      return MakeError(ErrorCode::kNumericalFailure,
                       "calibration solve failed: " + robust.summary.message);
    }
    std::vector<double> norms;
    std::vector<double> all_norms(obs->size(), 0.0);
    for (std::size_t k = 0; k < obs->size(); ++k) {
      bool ok = false;
      const Eigen::Vector2d q = Predict(*p, (*obs)[k], board_points, &ok);
      all_norms[k] = ok ? ((*obs)[k].observed_px - (*obs)[k].bias_px - q).norm() : 1e9;
      norms.push_back(all_norms[k]);
    }
    const double gate = std::max(opt.outlier_sigmas * RobustSigma(norms), opt.min_outlier_px);
    for (std::size_t k = 0; k < obs->size(); ++k)
      (*obs)[k].outlier = all_norms[k] > gate;
    solved = SolveJoint(p, *obs, board_points, opt, false, round + 1 == rounds);
    *iterations += static_cast<int>(solved.summary.iterations.size());
    if (!solved.summary.IsSolutionUsable()) {
      return MakeError(ErrorCode::kNumericalFailure,
                       "calibration solve failed: " + solved.summary.message);
    }
  }
  return solved;
}

// The models, their σ and the Tsai starts from the solved parameters.
void FillModels(const Parameters& p, const SolveOutput& solved,
                const internal::CameraInitialization& left_init,
                const internal::CameraInitialization& right_init, camera::ImageSize size,
                StereoCalibrationResult* r) {
  const RigidTransform T_right_from_left = PoseFromArray(p.T_right_from_left.data());
  r->T_left_from_right = T_right_from_left.Inverse();
  r->baseline_m = r->T_left_from_right.t.norm();
  const Eigen::Vector3d t(p.T_right_from_left[3], p.T_right_from_left[4], p.T_right_from_left[5]);
  // |t| of T_right_from_left equals the baseline; its σ along t's direction.
  const Eigen::Vector3d u = t.normalized();
  const Eigen::Matrix3d cov_t = solved.cov_extrinsics.bottomRightCorner<3, 3>();
  r->baseline_sigma_m = std::sqrt(u.dot(cov_t * u));
  r->left_camera.intrinsics = camera::CahvorIntrinsics::FromArray(p.left.data());
  r->right_camera.intrinsics = camera::CahvorIntrinsics::FromArray(p.right.data());
  for (int i = 0; i < 4; ++i) {
    r->left_camera.intrinsics_sigma_px(i) = std::sqrt(solved.cov_left(i, i));
    r->right_camera.intrinsics_sigma_px(i) = std::sqrt(solved.cov_right(i, i));
  }
  r->left = camera::CahvorModel::FromIntrinsics(r->left_camera.intrinsics, {}, size);
  r->right =
      camera::CahvorModel::FromIntrinsics(r->right_camera.intrinsics, r->T_left_from_right, size);
  r->left_camera.tsai = left_init.tsai;
  r->left_camera.tsai_rms_px = left_init.tsai_rms_px;
  r->right_camera.tsai = right_init.tsai;
  r->right_camera.tsai.T_camera_from_world = T_right_from_left;
  r->right_camera.tsai_rms_px = right_init.tsai_rms_px;
}

// Every observation's residual, and the RMS per camera, per view and in all.
void FillResiduals(const Parameters& p, const std::vector<Observation>& obs,
                   const std::vector<Eigen::Vector3d>& board_points, int n_views,
                   StereoCalibrationResult* r) {
  r->views.resize(static_cast<std::size_t>(n_views));
  std::vector<double> sum_sq_view(static_cast<std::size_t>(2 * n_views), 0.0);
  std::vector<int> count_view(static_cast<std::size_t>(2 * n_views), 0);
  double sum_sq[2] = {0, 0};
  int count[2] = {0, 0};
  for (const auto& o : obs) {
    bool ok = false;
    const Eigen::Vector2d q = Predict(p, o, board_points, &ok);
    Residual res;
    res.view = o.view;
    res.camera = o.camera;
    res.feature = o.feature;
    res.observed_px = o.observed_px;
    res.residual_px =
        ok ? Eigen::Vector2d(o.observed_px - o.bias_px - q) : Eigen::Vector2d::Constant(kNaN);
    res.outlier = o.outlier || !ok;
    r->residuals.push_back(res);
    if (res.outlier) {
      ++r->outliers_dropped;
      continue;
    }
    const int c = static_cast<int>(o.camera);
    const double e2 = res.residual_px.squaredNorm();
    sum_sq[c] += e2;
    ++count[c];
    sum_sq_view[static_cast<std::size_t>(2 * o.view + c)] += e2;
    ++count_view[static_cast<std::size_t>(2 * o.view + c)];
  }
  for (int i = 0; i < n_views; ++i) {
    ViewResult& v = r->views[static_cast<std::size_t>(i)];
    const auto li = static_cast<std::size_t>(2 * i), ri = li + 1;
    v.used_left = count_view[li] > 0;
    v.used_right = count_view[ri] > 0;
    v.rms_left_px = v.used_left ? std::sqrt(sum_sq_view[li] / count_view[li]) : 0.0;
    v.rms_right_px = v.used_right ? std::sqrt(sum_sq_view[ri] / count_view[ri]) : 0.0;
    v.T_left_from_board = PoseFromArray(p.T_left_from_board[static_cast<std::size_t>(i)].data());
  }
  r->left_camera.observations = count[0];
  r->right_camera.observations = count[1];
  r->left_camera.rms_px = count[0] > 0 ? std::sqrt(sum_sq[0] / count[0]) : 0.0;
  r->right_camera.rms_px = count[1] > 0 ? std::sqrt(sum_sq[1] / count[1]) : 0.0;
  r->rms_px = std::sqrt((sum_sq[0] + sum_sq[1]) / std::max(1, count[0] + count[1]));
}

}  // namespace

Expected<StereoCalibrationResult> CalibrateStereo(const StereoObservations& obs_in,
                                                  const CalibrationOptions& opt) {
  const BoardSpec& board = obs_in.board;
  if (board.feature_count() <= 0 || !(board.spacing_m > 0)) {
    return MakeError(ErrorCode::kInvalidArgument, "the board spec has no features");
  }
  if (!obs_in.size.known()) {
    return MakeError(ErrorCode::kInvalidArgument, "the image size is not set");
  }
  const std::vector<Eigen::Vector3d> board_points = BoardPoints(board);
  const int n_views = static_cast<int>(obs_in.views.size());
  FeatureLists left_px, right_px;
  PALACE_RETURN_IF_ERROR(CollectFeatureLists(obs_in, opt, &left_px, &right_px));
  const int threads = opt.threads > 0
                          ? opt.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  // Stage 1: each camera alone, up to its Tsai model.
  auto left_init = internal::InitializeCamera(left_px, board_points, obs_in.size, threads, "left");
  if (!left_init) return left_init.error();
  auto right_init =
      internal::InitializeCamera(right_px, board_points, obs_in.size, threads, "right");
  if (!right_init) return right_init.error();

  Parameters p;
  PALACE_RETURN_IF_ERROR(InitialParameters(*left_init, *right_init, n_views, &p));
  std::vector<Observation> obs = FlattenObservations(left_px, right_px);
  int iterations = 0;
  auto solved = SolveWithOutlierGate(board, board_points, opt, &p, &obs, &iterations);
  if (!solved) return solved.error();

  StereoCalibrationResult r;
  FillModels(p, *solved, *left_init, *right_init, obs_in.size, &r);
  FillResiduals(p, obs, board_points, n_views, &r);
  r.solver_iterations = iterations;
  r.solver_report = solved->summary.BriefReport();
  return r;
}

}  // namespace palace::calib
