// Random draws that are the same on every platform and standard library (std::*_distribution
// are not specified bit for bit): scenes and sequences must be reproducible from their seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace palace::sim::internal {

class DeterministicRandom {
 public:
  explicit DeterministicRandom(std::uint64_t seed) : m_engine(seed) {}
  // Uniform in (0, 1), never 0 or 1.
  double Uniform() {
    const std::uint64_t hi = m_engine() >> 11;  // 53 bits
    return (static_cast<double>(hi) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal by Box–Muller (both values used).
  double Normal() {
    if (m_has_spare) {
      m_has_spare = false;
      return m_spare;
    }
    const double r = std::sqrt(-2.0 * std::log(Uniform()));
    const double a = 6.283185307179586 * Uniform();
    m_spare = r * std::sin(a);
    m_has_spare = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 m_engine;
  double m_spare = 0;
  bool m_has_spare = false;
};

}  // namespace palace::sim::internal
