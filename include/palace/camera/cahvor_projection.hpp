// The CAHV and CAHVOR projections, templated on the scalar type.
//
// One implementation serves double-precision models (CahvModel, CahvorModel) and Ceres's
// automatic differentiation in calibration, so the model that is fitted is exactly the model
// that is written out and used in flight.
//
// CAHV (Yakimovsky & Cunningham 1978; thesis Table 2.2, eqs. 2.2–2.3), for a point P:
//   x = (P − C)·H / (P − C)·A,   y = (P − C)·V / (P − C)·A.
// CAHVOR adds radial distortion about the optical axis O (Gennery): with d = P − C,
//   ω = d·O,  λ = d − ω O,  τ = |λ|² / ω²,  μ = R₀ + R₁ τ + R₂ τ²,
// P is replaced by P' = P + μ λ before the CAHV projection. τ is the squared tangent of the
// angle between d and O, so the distortion depends on the ray direction only: CAHVOR is a
// central model and every ray passes through C.
#pragma once

#include <Eigen/Core>

namespace palace::camera {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector2 = Eigen::Matrix<T, 2, 1>;

// CAHV projection of d = P − C. Returns false (and leaves q unset) when the point is not in
// front of the camera, (P − C)·A <= 0.
template <typename T>
bool ProjectCahvDirection(const Vector3<T>& A, const Vector3<T>& H, const Vector3<T>& V,
                          const Vector3<T>& d, Vector2<T>* q) {
  const T z = d.dot(A);
  if (!(z > T(0))) return false;
  (*q)(0) = d.dot(H) / z;
  (*q)(1) = d.dot(V) / z;
  return true;
}

// CAHVOR's distortion of a direction d (= P − C): returns d' = d + μ λ. Returns false when d
// is not in front of the distortion axis (ω <= 0), where τ is undefined.
template <typename T>
bool DistortCahvorDirection(const Vector3<T>& O, const Vector3<T>& R, const Vector3<T>& d,
                            Vector3<T>* d_distorted) {
  const T omega = d.dot(O);
  if (!(omega > T(0))) return false;
  const Vector3<T> lambda = d - omega * O;
  const T tau = lambda.squaredNorm() / (omega * omega);
  const T mu = R(0) + tau * (R(1) + tau * R(2));
  *d_distorted = d + mu * lambda;
  return true;
}

// Full CAHVOR projection of world point P. Returns false for points behind the camera.
template <typename T>
bool ProjectCahvor(const Vector3<T>& C, const Vector3<T>& A, const Vector3<T>& H,
                   const Vector3<T>& V, const Vector3<T>& O, const Vector3<T>& R,
                   const Vector3<T>& P, Vector2<T>* q) {
  Vector3<T> d_distorted;
  if (!DistortCahvorDirection<T>(O, R, P - C, &d_distorted)) return false;
  return ProjectCahvDirection<T>(A, H, V, d_distorted, q);
}

}  // namespace palace::camera
