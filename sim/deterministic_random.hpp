// Random draws that are the same on every platform and standard library: the mt19937 engine's
// sequence is fixed by the standard, std::*_distribution are not, and scenes, sequences and
// sensor noise must be reproducible from their seed. palace maps the raw bits itself.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace palace::sim::internal {

class DeterministicRandom {
 public:
  explicit DeterministicRandom(std::uint32_t seed) : m_engine(seed) {}
  std::uint32_t Bits() { return static_cast<std::uint32_t>(m_engine()); }
  // Uniform in [0, 1) with 32-bit resolution.
  double Unit() { return Bits() * (1.0 / 4294967296.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  // Uniform in {0, ..., n − 1} (multiply-shift; n ≤ 2^31).
  int Below(int n) {
    return static_cast<int>((static_cast<std::uint64_t>(Bits()) * static_cast<std::uint64_t>(n)) >>
                            32);
  }
  // Standard normal by Box–Muller (both values used).
  double Normal() {
    if (m_has_spare) {
      m_has_spare = false;
      return m_spare;
    }
    const double u = (Bits() + 0.5) * (1.0 / 4294967296.0);  // (0, 1): log(u) is finite
    const double r = std::sqrt(-2.0 * std::log(u));
    const double a = 6.283185307179586 * Unit();
    m_spare = r * std::sin(a);
    m_has_spare = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937 m_engine;
  double m_spare = 0;
  bool m_has_spare = false;
};

// A 32-bit seed from a 64-bit one and a stream number (frame, camera): splitmix64's finaliser,
// so nearby inputs give unrelated seeds.
inline std::uint32_t MixSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<std::uint32_t>((z ^ (z >> 31)) >> 32);
}

}  // namespace palace::sim::internal
