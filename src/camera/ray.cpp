#include "palace/camera/ray.hpp"

#include <Eigen/LU>

namespace palace::camera {

bool UnitRayJacobian(const Eigen::Matrix<double, 2, 3>& dq_dv, const Eigen::Vector3d& v,
                     Eigen::Matrix<double, 3, 2>* dv_dq) {
  Eigen::Matrix3d M;
  M.topRows<2>() = dq_dv;
  M.row(2) = v.transpose();
  Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
  if (!lu.isInvertible()) return false;
  Eigen::Matrix<double, 3, 2> rhs = Eigen::Matrix<double, 3, 2>::Zero();
  rhs(0, 0) = 1.0;
  rhs(1, 1) = 1.0;
  *dv_dq = lu.solve(rhs);
  return true;
}

}  // namespace palace::camera
