#include "palace/sim/rangefinder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "scene_mesh.hpp"

namespace palace::sim {

WorldRayCaster::WorldRayCaster(const World& world) {
  const std::vector<internal::Vertex> mesh = internal::BuildSceneMesh(world);
  for (std::size_t i = 0; i + 2 < mesh.size(); i += 3) {
    auto p = [&](std::size_t k) {
      return Eigen::Vector3d(mesh[k].position[0], mesh[k].position[1], mesh[k].position[2]);
    };
    const Eigen::Vector3d a = p(i);
    m_triangles.push_back({a, p(i + 1) - a, p(i + 2) - a});
  }
}

std::optional<double> WorldRayCaster::Cast(const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& direction) const {
  // Möller–Trumbore against every triangle; a few thousand triangles make an acceleration
  // structure unnecessary at the rangefinder's rate.
  double best = std::numeric_limits<double>::infinity();
  for (const Triangle& t : m_triangles) {
    const Eigen::Vector3d p = direction.cross(t.e2);
    const double det = t.e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = origin - t.a;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(t.e1);
    const double v = direction.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double distance = t.e2.dot(q) * inv;
    if (distance > 0.0 && distance < best) best = distance;
  }
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

SimulatedRangefinder::SimulatedRangefinder(const RangefinderErrorModel& model, std::uint32_t seed)
    : m_model(model), m_rng(seed) {
  std::uniform_real_distribution<double> bias(-model.accuracy_m, model.accuracy_m);
  m_bias_m = bias(m_rng);
}

std::optional<double> SimulatedRangefinder::Measure(std::optional<double> true_range_m) {
  if (!true_range_m || *true_range_m > m_model.max_range_m) return std::nullopt;
  std::normal_distribution<double> noise(0.0, m_model.noise_sigma_m);
  return *true_range_m + m_bias_m + noise(m_rng);
}

}  // namespace palace::sim
