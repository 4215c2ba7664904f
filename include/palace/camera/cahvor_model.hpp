// CAHVOR: CAHV plus radial distortion about an optical axis O with coefficients R
// (thesis Table 2.2; the O/R terms are Gennery's, see cahvor_projection.hpp for the equations).
//
// The model is central: every ray starts at C. Projection is closed-form; unprojection
// inverts the distortion exactly with a safeguarded Newton iteration on the one scalar it
// changes, the tangent of the ray's angle to O.
#pragma once

#include <Eigen/Core>

#include "palace/camera/cahv_model.hpp"
#include "palace/core/frames.hpp"

namespace palace::camera {

// CAHVOR intrinsics in a camera frame (x right, y down, z forward), as mrcal's
// LENSMODEL_CAHVOR: H = fx x̂ + cx ẑ, V = fy ŷ + cy ẑ, A = ẑ,
// O = (sin α cos β, sin β, cos α cos β), R = (r0, r1, r2).
struct CahvorIntrinsics {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  double alpha_rad = 0, beta_rad = 0;
  double r0 = 0, r1 = 0, r2 = 0;

  // mrcal's order: fx, fy, cx, cy, alpha, beta, r0, r1, r2.
  static constexpr int kCount = 9;
  void ToArray(double* out9) const;
  static CahvorIntrinsics FromArray(const double* in9);
};

class CahvorModel {
 public:
  CahvorModel() = default;
  CahvorModel(const CahvModel& cahv, const Eigen::Vector3d& O, const Eigen::Vector3d& R)
      : m_cahv(cahv), m_O(O), m_R(R) {}
  // A CAHV model as CAHVOR with no distortion (O = A, R = 0).
  explicit CahvorModel(const CahvModel& cahv)
      : m_cahv(cahv), m_O(cahv.A()), m_R(Eigen::Vector3d::Zero()) {}

  // The model of a camera with these intrinsics whose camera frame is T_frame_from_camera in
  // the model's frame (so C = T.t).
  static CahvorModel FromIntrinsics(const CahvorIntrinsics& intrinsics,
                                    const RigidTransform& T_frame_from_camera, ImageSize size = {});

  // The inverse of FromIntrinsics: intrinsics and camera pose. Fails (kUnsupported) when H
  // and V are not orthogonal after removing A (a skewed imager), which the intrinsics
  // cannot express; tolerance 1e-6 relative.
  Expected<std::pair<CahvorIntrinsics, RigidTransform>> ToIntrinsics() const;

  // As CahvModel::Validate, plus |O| = 1 within 1e-3 and O·A > 0.
  Status Validate() const;

  // Projects a point (metres, model frame). False when the point is behind the camera or
  // the distortion axis. dq_dp: optional 2×3 Jacobian.
  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* q,
               Eigen::Matrix<double, 2, 3>* dq_dp = nullptr) const;

  // The ray through pixel q (origin C, unit direction). False when q lies beyond the image
  // of the distortion's fold (strong barrel distortion folds back on itself) or the model is
  // degenerate. dv_dq: optional 3×2 Jacobian of the unit direction.
  bool Unproject(const Eigen::Vector2d& q, Ray* ray,
                 Eigen::Matrix<double, 3, 2>* dv_dq = nullptr) const;

  const CahvModel& cahv() const { return m_cahv; }
  const Eigen::Vector3d& C() const { return m_cahv.C(); }
  const Eigen::Vector3d& A() const { return m_cahv.A(); }
  const Eigen::Vector3d& H() const { return m_cahv.H(); }
  const Eigen::Vector3d& V() const { return m_cahv.V(); }
  const Eigen::Vector3d& O() const { return m_O; }
  const Eigen::Vector3d& R() const { return m_R; }
  const ImageSize& size() const { return m_cahv.size(); }
  void set_size(ImageSize size) { m_cahv.set_size(size); }

 private:
  CahvModel m_cahv;
  Eigen::Vector3d m_O = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d m_R = Eigen::Vector3d::Zero();
};

}  // namespace palace::camera
