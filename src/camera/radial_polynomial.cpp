#include "palace/camera/radial_polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace palace::camera {

double RadialPolynomial(const Eigen::Vector3d& c, double k) {
  const double t = k * k;
  return k * (1.0 + c(0) + t * (c(1) + t * c(2)));
}

double RadialPolynomialDerivative(const Eigen::Vector3d& c, double k) {
  const double t = k * k;
  return 1.0 + c(0) + t * (3.0 * c(1) + 5.0 * t * c(2));
}

double RadialPolynomialFold(const Eigen::Vector3d& c) {
  // dg/dk = 0  ⇔  5 c2 s² + 3 c1 s + (1 + c0) = 0 with s = k².
  const double a = 5.0 * c(2), b = 3.0 * c(1), c0 = 1.0 + c(0);
  double s_min = std::numeric_limits<double>::infinity();
  if (std::abs(a) < 1e-300) {
    if (b < 0) s_min = -c0 / b;
  } else {
    const double disc = b * b - 4 * a * c0;
    if (disc >= 0) {
      const double r = std::sqrt(disc);
      for (double s : {(-b - r) / (2 * a), (-b + r) / (2 * a)}) {
        if (s > 0) s_min = std::min(s_min, s);
      }
    }
  }
  return std::sqrt(s_min);
}

bool InvertRadialPolynomial(const Eigen::Vector3d& c, double value, double* k) {
  if (!(1.0 + c(0) > 0) || !(value >= 0)) return false;
  double lo = 0.0;
  double hi = RadialPolynomialFold(c);
  if (std::isfinite(hi)) {
    if (value > RadialPolynomial(c, hi)) return false;
  } else {
    hi = std::max(1.0, value);
    while (RadialPolynomial(c, hi) < value) {
      hi *= 2.0;
      if (hi > 1e12) return false;
    }
  }
  double x = std::clamp(value / (1.0 + c(0)), lo, hi);
  for (int it = 0; it < 100; ++it) {
    const double f = RadialPolynomial(c, x) - value;
    if (std::abs(f) <= 1e-15 * std::max(1.0, value)) break;
    if (f > 0) {
      hi = x;
    } else {
      lo = x;
    }
    const double df = RadialPolynomialDerivative(c, x);
    double next = df > 0 ? x - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == x) break;
    x = next;
  }
  *k = x;
  return true;
}

}  // namespace palace::camera
