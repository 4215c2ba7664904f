// CAHV: the linear (pinhole) JPL camera model (thesis Table 2.2, eqs. 2.2–2.3).
//
// Vectors are in the model's frame (for palace's stereo models, the rig frame of
// docs/conventions.md; for calibration output, the left camera's frame). C is in metres; A is
// a unit vector along the optical axis; H and V are in pixels per unit of A-distance and
// encode focal lengths, principal point and the horizontal/vertical image axes:
//   Hc = A·H, Hs = |A × H| (x focal length), Vc = A·V, Vs = |A × V|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "palace/camera/image_size.hpp"
#include "palace/camera/ray.hpp"
#include "palace/core/expected.hpp"

namespace palace::camera {

// Focal lengths and principal point recovered from CAHV vectors (the "Hs, Hc, Vs, Vc" lines
// of a JPL file), and the angle θ between the image axes (−π/2 for a square-pixel camera, as
// JPL writes it).
struct CahvInternals {
  double hs_px = 0;
  double hc_px = 0;
  double vs_px = 0;
  double vc_px = 0;
  double theta_rad = 0;
};

class CahvModel {
 public:
  CahvModel() = default;
  CahvModel(const Eigen::Vector3d& C, const Eigen::Vector3d& A, const Eigen::Vector3d& H,
            const Eigen::Vector3d& V, ImageSize size = {})
      : m_C(C), m_A(A), m_H(H), m_V(V), m_size(size) {}

  // A model with the given pinhole intrinsics (pixels) whose camera frame has orientation
  // R_frame_from_camera and centre C_frame (metres) in the model's frame.
  static CahvModel FromPinhole(double fx_px, double fy_px, double cx_px, double cy_px,
                               const Eigen::Matrix3d& R_frame_from_camera,
                               const Eigen::Vector3d& C_frame, ImageSize size = {});

  // Checks that the vectors describe a camera: finite, |A| = 1 within 1e-3, and A, H, V
  // linearly independent. The message names the offending vector.
  Status Validate() const;

  // Projects a point (metres, model frame) to a pixel. Returns false when the point is not
  // in front of the camera. dq_dp: optional 2×3 Jacobian of the pixel w.r.t. the point.
  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* q,
               Eigen::Matrix<double, 2, 3>* dq_dp = nullptr) const;

  // The ray through pixel q: origin C, unit direction with direction·A > 0. dv_dq: optional
  // 3×2 Jacobian of the unit direction w.r.t. the pixel. Returns false only for a degenerate
  // model.
  bool Unproject(const Eigen::Vector2d& q, Ray* ray,
                 Eigen::Matrix<double, 3, 2>* dv_dq = nullptr) const;

  CahvInternals Internals() const;

  const Eigen::Vector3d& C() const { return m_C; }
  const Eigen::Vector3d& A() const { return m_A; }
  const Eigen::Vector3d& H() const { return m_H; }
  const Eigen::Vector3d& V() const { return m_V; }
  const ImageSize& size() const { return m_size; }
  void set_size(ImageSize size) { m_size = size; }

 private:
  Eigen::Vector3d m_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d m_A = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d m_H = Eigen::Vector3d::UnitX();
  Eigen::Vector3d m_V = Eigen::Vector3d::UnitY();
  ImageSize m_size;
};

// The direction (not normalised) of the CAHV ray through pixel q, with d·A > 0:
// d = (H − xA) × (V − yA), sign-corrected. Shared by CAHV and CAHVOR unprojection.
Eigen::Vector3d CahvRayDirection(const Eigen::Vector3d& A, const Eigen::Vector3d& H,
                                 const Eigen::Vector3d& V, const Eigen::Vector2d& q);

// Jacobian of the CAHV pixel w.r.t. the (distorted) direction d at that direction.
Eigen::Matrix<double, 2, 3> CahvProjectionJacobian(const Eigen::Vector3d& A,
                                                   const Eigen::Vector3d& H,
                                                   const Eigen::Vector3d& V,
                                                   const Eigen::Vector3d& d);

}  // namespace palace::camera
