// Ceres cost functors of the calibration (internal to src/calib).
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>

#include "palace/camera/cahvor_projection.hpp"

namespace palace::calib::internal {

// Projects a camera-frame point through CAHVOR intrinsics (mrcal's order: fx, fy, cx, cy,
// α, β, r0, r1, r2) with the one projection implementation of cahvor_projection.hpp.
template <typename T>
bool ProjectIntrinsics(const T* intrinsics, const T* p_camera, T* q) {
  using camera::Vector2;
  using camera::Vector3;
  const Vector3<T> zero(T(0), T(0), T(0));
  const Vector3<T> A(T(0), T(0), T(1));
  const Vector3<T> H(intrinsics[0], T(0), intrinsics[2]);
  const Vector3<T> V(T(0), intrinsics[1], intrinsics[3]);
  using std::cos;
  using std::sin;
  const Vector3<T> O(sin(intrinsics[4]) * cos(intrinsics[5]), sin(intrinsics[5]),
                     cos(intrinsics[4]) * cos(intrinsics[5]));
  const Vector3<T> R(intrinsics[6], intrinsics[7], intrinsics[8]);
  const Vector3<T> P(p_camera[0], p_camera[1], p_camera[2]);
  Vector2<T> uv;
  if (!camera::ProjectCahvor<T>(zero, A, H, V, O, R, P, &uv)) return false;
  q[0] = uv(0);
  q[1] = uv(1);
  return true;
}

// A 6-vector pose (angle-axis, translation) applied to a point: p_a = R(aa) p_b + t.
template <typename T>
void TransformPoint(const T* pose, const T* p, T* out) {
  ceres::AngleAxisRotatePoint(pose, p, out);
  out[0] += pose[3];
  out[1] += pose[4];
  out[2] += pose[5];
}

// A board feature seen by the left camera: parameters (left intrinsics, T_left_from_board).
struct LeftFeatureCost {
  LeftFeatureCost(const Eigen::Vector2d& observed_px, const Eigen::Vector3d& p_board)
      : m_observed(observed_px), m_p_board(p_board) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* T_left_from_board, T* residual) const {
    const T p_board[3] = {T(m_p_board.x()), T(m_p_board.y()), T(m_p_board.z())};
    T p_left[3];
    TransformPoint(T_left_from_board, p_board, p_left);
    T q[2];
    if (!ProjectIntrinsics(intrinsics, p_left, q)) return false;
    residual[0] = q[0] - T(m_observed.x());
    residual[1] = q[1] - T(m_observed.y());
    return true;
  }

  Eigen::Vector2d m_observed;
  Eigen::Vector3d m_p_board;
};

// A board feature seen by the right camera: (right intrinsics, T_left_from_board,
// T_right_from_left).
struct RightFeatureCost {
  RightFeatureCost(const Eigen::Vector2d& observed_px, const Eigen::Vector3d& p_board)
      : m_observed(observed_px), m_p_board(p_board) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* T_left_from_board, const T* T_right_from_left,
                  T* residual) const {
    const T p_board[3] = {T(m_p_board.x()), T(m_p_board.y()), T(m_p_board.z())};
    T p_left[3], p_right[3];
    TransformPoint(T_left_from_board, p_board, p_left);
    TransformPoint(T_right_from_left, p_left, p_right);
    T q[2];
    if (!ProjectIntrinsics(intrinsics, p_right, q)) return false;
    residual[0] = q[0] - T(m_observed.x());
    residual[1] = q[1] - T(m_observed.y());
    return true;
  }

  Eigen::Vector2d m_observed;
  Eigen::Vector3d m_p_board;
};

// Tsai's calibration residual (Tsai 1986; thesis Table 2.1), compared in undistorted
// normalised coordinates so that no cubic has to be solved inside the optimiser:
//   x_d = K⁻¹ q_observed,  x_u = x_d (1 + κ |x_d|²),  residual = f (x_u − π(T p_board)).
// Parameters: (fx, fy, cx, cy, κ), T_camera_from_board.
struct TsaiFeatureCost {
  TsaiFeatureCost(const Eigen::Vector2d& observed_px, const Eigen::Vector3d& p_board)
      : m_observed(observed_px), m_p_board(p_board) {}

  template <typename T>
  bool operator()(const T* tsai, const T* T_camera_from_board, T* residual) const {
    const T p_board[3] = {T(m_p_board.x()), T(m_p_board.y()), T(m_p_board.z())};
    T p[3];
    TransformPoint(T_camera_from_board, p_board, p);
    if (!(p[2] > T(0))) return false;
    const T x_d = (T(m_observed.x()) - tsai[2]) / tsai[0];
    const T y_d = (T(m_observed.y()) - tsai[3]) / tsai[1];
    const T s = T(1) + tsai[4] * (x_d * x_d + y_d * y_d);
    residual[0] = tsai[0] * (x_d * s - p[0] / p[2]);
    residual[1] = tsai[1] * (y_d * s - p[1] / p[2]);
    return true;
  }

  Eigen::Vector2d m_observed;
  Eigen::Vector3d m_p_board;
};

}  // namespace palace::calib::internal
