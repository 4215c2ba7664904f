// A ray in 3D: the set of points origin + s * direction, s >= 0.
#pragma once

#include <Eigen/Core>

namespace palace::camera {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();      // metres, in the model's frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit length
};

// Jacobian of a unit-ray unprojection from the Jacobian of the projection at that ray.
//
// For a camera that projects direction v to pixel q with dq_dv (2×3), the unit direction
// v(q) obeys dq_dv dv = dq and vᵀ dv = 0 (|v| = 1), so dv_dq = [dq_dv; vᵀ]⁻¹ [I₂; 0].
// Shared by every model, so all unprojection Jacobians are exactly consistent with their
// projection Jacobians. Returns false when the system is singular.
bool UnitRayJacobian(const Eigen::Matrix<double, 2, 3>& dq_dv, const Eigen::Vector3d& v,
                     Eigen::Matrix<double, 3, 2>* dv_dq);

}  // namespace palace::camera
