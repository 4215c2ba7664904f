#include "palace/camera/cahv_model.hpp"

#include <cmath>
#include <string>

#include "palace/camera/cahvor_projection.hpp"

namespace palace::camera {
namespace {

bool AllFinite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

std::string Describe(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

}  // namespace

CahvModel CahvModel::FromPinhole(double fx_px, double fy_px, double cx_px, double cy_px,
                                 const Eigen::Matrix3d& R_frame_from_camera,
                                 const Eigen::Vector3d& C_frame, ImageSize size) {
  const Eigen::Vector3d x = R_frame_from_camera.col(0);
  const Eigen::Vector3d y = R_frame_from_camera.col(1);
  const Eigen::Vector3d z = R_frame_from_camera.col(2);
  return CahvModel(C_frame, z, fx_px * x + cx_px * z, fy_px * y + cy_px * z, size);
}

Status CahvModel::Validate() const {
  const struct {
    const char* name;
    const Eigen::Vector3d& v;
  } vectors[] = {{"C", m_C}, {"A", m_A}, {"H", m_H}, {"V", m_V}};
  for (const auto& [name, v] : vectors) {
    if (!AllFinite(v)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       std::string(name) + " is not finite: " + Describe(v));
    }
  }
  if (std::abs(m_A.norm() - 1.0) > 1e-3) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "A must be a unit vector, but |A| = " + std::to_string(m_A.norm()));
  }
  const double volume = std::abs(m_A.dot(m_H.cross(m_V)));
  if (!(volume > 1e-9 * m_H.norm() * m_V.norm())) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "A, H and V are linearly dependent: the model has no image plane");
  }
  if (m_size.width_px < 0 || m_size.height_px < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "negative image dimensions");
  }
  return Status::Ok();
}

Eigen::Vector3d CahvRayDirection(const Eigen::Vector3d& A, const Eigen::Vector3d& H,
                                 const Eigen::Vector3d& V, const Eigen::Vector2d& q) {
  // The ray lies in both planes (P − C)·(H − xA) = 0 and (P − C)·(V − yA) = 0 (eqs. 2.2–2.3
  // rearranged), so it is along their normals' cross product.
  Eigen::Vector3d d = (H - q.x() * A).cross(V - q.y() * A);
  if (d.dot(A) < 0) d = -d;
  return d;
}

Eigen::Matrix<double, 2, 3> CahvProjectionJacobian(const Eigen::Vector3d& A,
                                                   const Eigen::Vector3d& H,
                                                   const Eigen::Vector3d& V,
                                                   const Eigen::Vector3d& d) {
  const double z = d.dot(A);
  const double x = d.dot(H) / z;
  const double y = d.dot(V) / z;
  Eigen::Matrix<double, 2, 3> J;
  J.row(0) = (H - x * A).transpose() / z;
  J.row(1) = (V - y * A).transpose() / z;
  return J;
}

bool CahvModel::Project(const Eigen::Vector3d& p, Eigen::Vector2d* q,
                        Eigen::Matrix<double, 2, 3>* dq_dp) const {
  const Eigen::Vector3d d = p - m_C;
  if (!ProjectCahvDirection<double>(m_A, m_H, m_V, d, q)) return false;
  if (dq_dp != nullptr) *dq_dp = CahvProjectionJacobian(m_A, m_H, m_V, d);
  return true;
}

bool CahvModel::Unproject(const Eigen::Vector2d& q, Ray* ray,
                          Eigen::Matrix<double, 3, 2>* dv_dq) const {
  const Eigen::Vector3d d = CahvRayDirection(m_A, m_H, m_V, q);
  const double n = d.norm();
  if (!(n > 0) || !std::isfinite(n)) return false;
  ray->origin = m_C;
  ray->direction = d / n;
  if (dv_dq != nullptr) {
    return UnitRayJacobian(CahvProjectionJacobian(m_A, m_H, m_V, ray->direction), ray->direction,
                           dv_dq);
  }
  return true;
}

CahvInternals CahvModel::Internals() const {
  CahvInternals in;
  in.hc_px = m_A.dot(m_H);
  in.hs_px = m_A.cross(m_H).norm();
  in.vc_px = m_A.dot(m_V);
  in.vs_px = m_A.cross(m_V).norm();
  const Eigen::Vector3d h = (m_H - in.hc_px * m_A) / in.hs_px;
  const Eigen::Vector3d v = (m_V - in.vc_px * m_A) / in.vs_px;
  // JPL's sign convention: −π/2 for x right, y down, A forward.
  in.theta_rad = -std::atan2(h.cross(v).dot(m_A), h.dot(v));
  return in;
}

}  // namespace palace::camera
