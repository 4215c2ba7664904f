// The odd radial polynomial shared by CAHVOR and Tsai distortion:
//   g(k) = k (1 + c0 + c1 k² + c2 k⁴).
// CAHVOR distorts with it (k = tan of the angle to O, coefficients R0, R1, R2); Tsai undistorts
// with it (k = distorted normalised radius, coefficients 0, κ, 0; thesis Table 2.1).
#pragma once

#include <Eigen/Core>

namespace palace::camera {

// g(k) for coefficients c = (c0, c1, c2).
double RadialPolynomial(const Eigen::Vector3d& c, double k);
// dg/dk.
double RadialPolynomialDerivative(const Eigen::Vector3d& c, double k);
// The smallest k > 0 where dg/dk = 0 (the polynomial folds back), or +inf if it never does.
double RadialPolynomialFold(const Eigen::Vector3d& c);
// Solves g(k) = value for k in [0, fold) by safeguarded Newton iteration, to 1e-15 relative.
// False when value lies beyond g(fold) or 1 + c0 <= 0.
bool InvertRadialPolynomial(const Eigen::Vector3d& c, double value, double* k);

}  // namespace palace::camera
