#include "palace/sim/rangefinder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "scene_mesh.hpp"

namespace palace::sim {

WorldRayCaster::WorldRayCaster(const World& world) {
  const std::vector<internal::Vertex> mesh = internal::BuildSceneMesh(world);
  m_triangles.reserve(mesh.size() / 3);
  for (std::size_t i = 0; i + 2 < mesh.size(); i += 3) {
    auto p = [&](std::size_t k) {
      return Eigen::Vector3d(mesh[k].position[0], mesh[k].position[1], mesh[k].position[2]);
    };
    const Eigen::Vector3d a = p(i);
    for (std::size_t k = i; k < i + 3; ++k)
      m_top_d_m = std::min(m_top_d_m, static_cast<double>(mesh[k].position[2]));
    m_triangles.push_back(
        {a, p(i + 1) - a, p(i + 2) - a, static_cast<int>(std::lround(mesh[i].object_id))});
  }
}

double WorldRayCaster::Intersect(const Triangle& t, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& direction) {
  const Eigen::Vector3d p = direction.cross(t.e2);
  const double det = t.e1.dot(p);
  if (std::abs(det) < 1e-14) return -1;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = origin - t.a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return -1;
  const Eigen::Vector3d q = s.cross(t.e1);
  const double v = direction.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return -1;
  return t.e2.dot(q) * inv;
}

std::optional<RayHit> WorldRayCaster::CastHit(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction) const {
  // Every triangle: a few thousand make an acceleration structure unnecessary at the
  // rangefinder's rate.
  RayHit best{std::numeric_limits<double>::infinity(), -1, -1};
  for (std::size_t i = 0; i < m_triangles.size(); ++i) {
    const double d = Intersect(m_triangles[i], origin, direction);
    if (d > 0.0 && d < best.range_m) best = {d, static_cast<int>(i), m_triangles[i].object_id};
  }
  if (best.triangle < 0) return std::nullopt;
  return best;
}

std::optional<RayHit> WorldRayCaster::CastAmong(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& direction,
                                                const int* triangles, int count) const {
  RayHit best{std::numeric_limits<double>::infinity(), -1, -1};
  for (int k = 0; k < count; ++k) {
    const int i = triangles[k];
    if (i < 0 || i >= triangle_count() || i == best.triangle) continue;
    const Triangle& t = m_triangles[static_cast<std::size_t>(i)];
    const double d = Intersect(t, origin, direction);
    if (d > 0.0 && d < best.range_m) best = {d, i, t.object_id};
  }
  if (best.triangle < 0) return std::nullopt;
  return best;
}

std::optional<double> WorldRayCaster::Cast(const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& direction) const {
  const auto hit = CastHit(origin, direction);
  if (!hit) return std::nullopt;
  return hit->range_m;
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
