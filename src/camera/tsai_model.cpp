#include "palace/camera/tsai_model.hpp"

#include <cmath>
#include <string>

#include "palace/camera/radial_polynomial.hpp"

namespace palace::camera {
namespace {

Eigen::Vector3d TsaiPolynomial(double kappa) {
  return {0.0, kappa, 0.0};
}

}  // namespace

Status TsaiModel::Validate() const {
  const struct {
    const char* name;
    double value;
  } scalars[] = {{"fx_px", fx_px}, {"fy_px", fy_px}, {"skew_px", skew_px},
                 {"cx_px", cx_px}, {"cy_px", cy_px}, {"kappa", kappa}};
  for (const auto& [name, value] : scalars) {
    if (!std::isfinite(value)) {
      return MakeError(ErrorCode::kInvalidArgument, std::string(name) + " is not finite");
    }
  }
  if (!(fx_px > 0) || !(fy_px > 0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "focal lengths must be positive (fx_px = " + std::to_string(fx_px) +
                         ", fy_px = " + std::to_string(fy_px) + ")");
  }
  const Eigen::Matrix3d& R = T_camera_from_world.R;
  if (!R.allFinite() || !T_camera_from_world.t.allFinite()) {
    return MakeError(ErrorCode::kInvalidArgument, "pose is not finite");
  }
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "R_camera_from_world is not a proper rotation matrix");
  }
  return Status::Ok();
}

bool TsaiModel::Project(const Eigen::Vector3d& p_world, Eigen::Vector2d* q,
                        Eigen::Matrix<double, 2, 3>* dq_dp) const {
  const Eigen::Vector3d p = T_camera_from_world * p_world;
  if (!(p.z() > 0)) return false;
  const Eigen::Vector2d x_u = p.head<2>() / p.z();
  const double r_u = x_u.norm();
  double r_d = r_u;
  if (kappa != 0.0 && r_u > 0) {
    if (!InvertRadialPolynomial(TsaiPolynomial(kappa), r_u, &r_d)) return false;
  }
  const Eigen::Vector2d x_d = r_u > 0 ? Eigen::Vector2d(x_u * (r_d / r_u)) : x_u;
  (*q)(0) = fx_px * x_d.x() + skew_px * x_d.y() + cx_px;
  (*q)(1) = fy_px * x_d.y() + cy_px;
  if (dq_dp != nullptr) {
    Eigen::Matrix2d dq_dxd;
    dq_dxd << fx_px, skew_px, 0.0, fy_px;
    // x_u = x_d (1 + κ |x_d|²)  ⇒  dx_u/dx_d = (1 + κ r_d²) I + 2 κ x_d x_dᵀ.
    const Eigen::Matrix2d dxu_dxd = (1.0 + kappa * r_d * r_d) * Eigen::Matrix2d::Identity() +
                                    2.0 * kappa * x_d * x_d.transpose();
    Eigen::Matrix<double, 2, 3> dxu_dp;
    dxu_dp << 1.0 / p.z(), 0.0, -p.x() / (p.z() * p.z()),  //
        0.0, 1.0 / p.z(), -p.y() / (p.z() * p.z());
    *dq_dp = dq_dxd * dxu_dxd.inverse() * dxu_dp * T_camera_from_world.R;
  }
  return true;
}

bool TsaiModel::Unproject(const Eigen::Vector2d& q, Ray* ray,
                          Eigen::Matrix<double, 3, 2>* dv_dq) const {
  const double y_d = (q.y() - cy_px) / fy_px;
  const double x_d = (q.x() - cx_px - skew_px * y_d) / fx_px;
  const double r_d2 = x_d * x_d + y_d * y_d;
  if (std::sqrt(r_d2) > RadialPolynomialFold(TsaiPolynomial(kappa))) return false;
  const double s = 1.0 + kappa * r_d2;
  const Eigen::Vector3d d_camera(x_d * s, y_d * s, 1.0);
  const RigidTransform T_world_from_camera = T_camera_from_world.Inverse();
  ray->origin = T_world_from_camera.t;
  ray->direction = (T_world_from_camera.R * d_camera).normalized();
  if (dv_dq != nullptr) {
    Eigen::Vector2d q_check;
    Eigen::Matrix<double, 2, 3> dq_dv;
    if (!Project(ray->origin + ray->direction, &q_check, &dq_dv)) return false;
    return UnitRayJacobian(dq_dv, ray->direction, dv_dq);
  }
  return true;
}

}  // namespace palace::camera
