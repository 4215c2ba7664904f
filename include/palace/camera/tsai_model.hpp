// The Tsai camera model (Tsai 1986; thesis Table 2.1, eq. 2.1): a pinhole with first-order
// radial distortion and a world-to-camera pose.
//
// Pixel ↔ normalised coordinates (dimensionless, camera frame x right, y down, z forward):
//   u = fx x_d + skew y_d + cx,  v = fy y_d + cy                                  (eq. 2.1)
// and Tsai's distortion maps distorted to undistorted normalised coordinates:
//   x_u = x_d (1 + κ r_d²),  r_d = |x_d|.
// Projection therefore solves Tsai's cubic r_d + κ r_d³ = r_u; unprojection is closed-form.
// Table 2.1 has one focal length f and a skew Sx; we keep fx and fy separate (fy = fx for
// Tsai's square-pixel model) because real imagers and OpenCV's results have both.
#pragma once

#include <Eigen/Core>

#include "palace/camera/image_size.hpp"
#include "palace/camera/ray.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::camera {

struct TsaiModel {
  double fx_px = 0;
  double fy_px = 0;
  double skew_px = 0;  // Table 2.1's Sx: the K(0,1) term of eq. 2.1
  double cx_px = 0;    // centre of radial distortion = principal point (Table 2.1 Cx, Cy)
  double cy_px = 0;
  double kappa = 0;  // κ, per squared normalised radius (dimensionless)
  // Table 2.1's R_X..R_Z, T_X..T_Z: p_camera = R p_world + t.
  RigidTransform T_camera_from_world;
  ImageSize size;

  // Finite parameters, positive focal lengths, proper rotation; the message names the field.
  Status Validate() const;

  // World point → pixel. False for points behind the camera or beyond the radius where
  // κ < 0 folds the image back. dq_dp: optional 2×3 Jacobian.
  bool Project(const Eigen::Vector3d& p_world, Eigen::Vector2d* q,
               Eigen::Matrix<double, 2, 3>* dq_dp = nullptr) const;

  // Pixel → ray in the world frame (origin at the camera centre). False beyond the fold.
  // dv_dq: optional 3×2 Jacobian of the unit direction.
  bool Unproject(const Eigen::Vector2d& q, Ray* ray,
                 Eigen::Matrix<double, 3, 2>* dv_dq = nullptr) const;
};

}  // namespace palace::camera
