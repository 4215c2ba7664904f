// Central-difference Jacobians, to check analytic ones.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace palace::test {

// d f / d x at x by central differences with step h.
template <int kOut, int kIn>
Eigen::Matrix<double, kOut, kIn> NumericJacobian(
    const std::function<Eigen::Matrix<double, kOut, 1>(const Eigen::Matrix<double, kIn, 1>&)>& f,
    const Eigen::Matrix<double, kIn, 1>& x, double h) {
  Eigen::Matrix<double, kOut, kIn> J;
  for (int i = 0; i < kIn; ++i) {
    Eigen::Matrix<double, kIn, 1> xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    J.col(i) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

}  // namespace palace::test
