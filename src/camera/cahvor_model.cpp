#include "palace/camera/cahvor_model.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "palace/camera/cahvor_projection.hpp"
#include "palace/camera/radial_polynomial.hpp"

namespace palace::camera {

void CahvorIntrinsics::ToArray(double* out) const {
  out[0] = fx_px;
  out[1] = fy_px;
  out[2] = cx_px;
  out[3] = cy_px;
  out[4] = alpha_rad;
  out[5] = beta_rad;
  out[6] = r0;
  out[7] = r1;
  out[8] = r2;
}

CahvorIntrinsics CahvorIntrinsics::FromArray(const double* in) {
  return {in[0], in[1], in[2], in[3], in[4], in[5], in[6], in[7], in[8]};
}

CahvorModel CahvorModel::FromIntrinsics(const CahvorIntrinsics& in,
                                        const RigidTransform& T_frame_from_camera, ImageSize size) {
  const CahvModel cahv = CahvModel::FromPinhole(in.fx_px, in.fy_px, in.cx_px, in.cy_px,
                                                T_frame_from_camera.R, T_frame_from_camera.t, size);
  const Eigen::Vector3d O_camera(std::sin(in.alpha_rad) * std::cos(in.beta_rad),
                                 std::sin(in.beta_rad),
                                 std::cos(in.alpha_rad) * std::cos(in.beta_rad));
  return CahvorModel(cahv, T_frame_from_camera.R * O_camera, Eigen::Vector3d(in.r0, in.r1, in.r2));
}

Expected<std::pair<CahvorIntrinsics, RigidTransform>> CahvorModel::ToIntrinsics() const {
  PALACE_RETURN_IF_ERROR(Validate());
  const CahvInternals k = m_cahv.Internals();
  const Eigen::Vector3d h = (H() - k.hc_px * A()) / k.hs_px;
  const Eigen::Vector3d v = (V() - k.vc_px * A()) / k.vs_px;
  if (std::abs(h.dot(v)) > 1e-6) {
    return MakeError(ErrorCode::kUnsupported,
                     "H and V are not orthogonal (skewed imager, H'·V' = " +
                         std::to_string(h.dot(v)) + "): no fx/fy/cx/cy form");
  }
  Eigen::Matrix3d M;
  M.col(0) = h;
  M.col(1) = v;
  M.col(2) = A().normalized();
  if (M.determinant() < 0) {
    return MakeError(ErrorCode::kUnsupported,
                     "H, V, A form a left-handed frame (mirrored image): no camera-frame form");
  }
  // Nearest rotation, so the pose is exactly orthonormal.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  RigidTransform T;
  T.R = svd.matrixU() * svd.matrixV().transpose();
  T.t = C();
  const Eigen::Vector3d O_camera = (T.R.transpose() * m_O).normalized();
  CahvorIntrinsics in;
  in.fx_px = k.hs_px;
  in.fy_px = k.vs_px;
  in.cx_px = k.hc_px;
  in.cy_px = k.vc_px;
  in.alpha_rad = std::atan2(O_camera.x(), O_camera.z());
  in.beta_rad = std::asin(std::clamp(O_camera.y(), -1.0, 1.0));
  in.r0 = m_R(0);
  in.r1 = m_R(1);
  in.r2 = m_R(2);
  return std::make_pair(in, T);
}

Status CahvorModel::Validate() const {
  PALACE_RETURN_IF_ERROR(m_cahv.Validate());
  if (!m_O.allFinite()) return MakeError(ErrorCode::kInvalidArgument, "O is not finite");
  if (!m_R.allFinite()) return MakeError(ErrorCode::kInvalidArgument, "R is not finite");
  if (std::abs(m_O.norm() - 1.0) > 1e-3) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "O must be a unit vector, but |O| = " + std::to_string(m_O.norm()));
  }
  if (!(m_O.dot(A()) > 0)) {
    return MakeError(ErrorCode::kInvalidArgument, "O points away from the image (O·A <= 0)");
  }
  if (!(1.0 + m_R(0) > 0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "R0 <= -1 inverts the image: R0 = " + std::to_string(m_R(0)));
  }
  return Status::Ok();
}

bool CahvorModel::Project(const Eigen::Vector3d& p, Eigen::Vector2d* q,
                          Eigen::Matrix<double, 2, 3>* dq_dp) const {
  const Eigen::Vector3d d = p - C();
  Eigen::Vector3d d_distorted;
  if (!DistortCahvorDirection<double>(m_O, m_R, d, &d_distorted)) return false;
  if (!ProjectCahvDirection<double>(A(), H(), V(), d_distorted, q)) return false;
  if (dq_dp != nullptr) {
    // d' = d + μ λ:  dd'/dd = (1 + μ) I − μ O Oᵀ + λ (dμ/dτ) (dτ/dd)ᵀ,
    // dτ/dd = 2 λ / ω² − 2 |λ|² O / ω³.
    const double omega = d.dot(m_O);
    const Eigen::Vector3d lambda = d - omega * m_O;
    const double tau = lambda.squaredNorm() / (omega * omega);
    const double mu = m_R(0) + tau * (m_R(1) + tau * m_R(2));
    const double dmu_dtau = m_R(1) + 2.0 * tau * m_R(2);
    const Eigen::Vector3d dtau_dd = 2.0 * lambda / (omega * omega) - 2.0 * tau / omega * m_O;
    const Eigen::Matrix3d dd_dd = (1.0 + mu) * Eigen::Matrix3d::Identity() -
                                  mu * m_O * m_O.transpose() +
                                  dmu_dtau * lambda * dtau_dd.transpose();
    *dq_dp = CahvProjectionJacobian(A(), H(), V(), d_distorted) * dd_dd;
  }
  return true;
}

bool CahvorModel::Unproject(const Eigen::Vector2d& q, Ray* ray,
                            Eigen::Matrix<double, 3, 2>* dv_dq) const {
  const Eigen::Vector3d d_distorted = CahvRayDirection(A(), H(), V(), q).normalized();
  if (!d_distorted.allFinite()) return false;
  // Distortion keeps ω = d·O and scales λ by (1 + μ); undo it on k = |λ| / ω alone.
  const double omega = d_distorted.dot(m_O);
  if (!(omega > 0)) return false;
  const Eigen::Vector3d lambda_distorted = d_distorted - omega * m_O;
  const double k_distorted = lambda_distorted.norm() / omega;
  Eigen::Vector3d d = d_distorted;
  if (k_distorted > 1e-300) {
    double k = 0;
    if (!InvertRadialPolynomial(m_R, k_distorted, &k)) return false;
    d = omega * m_O + lambda_distorted * (k / k_distorted);
  }
  ray->origin = C();
  ray->direction = d.normalized();
  if (dv_dq != nullptr) {
    Eigen::Vector2d q_check;
    Eigen::Matrix<double, 2, 3> dq_dv;
    if (!Project(C() + ray->direction, &q_check, &dq_dv)) return false;
    return UnitRayJacobian(dq_dv, ray->direction, dv_dq);
  }
  return true;
}

}  // namespace palace::camera
