// The laser rangefinder of the simulated aircraft (thesis §2.2 MPE assumption 1, §5.4): an
// exact ray cast into the world, plus the Riegl LD90-3 class error model.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

// The first surface along a ray.
struct RayHit {
  double range_m = 0;  // along the unit direction
  int triangle = -1;   // the scene triangle (the renderer's gl_PrimitiveID)
  int object_id = -1;  // object_ids.hpp numbering
};

// Exact ray casting against the same triangles the renderer draws, in the same order.
class WorldRayCaster {
 public:
  explicit WorldRayCaster(const World& world);
  // Distance in metres along the unit direction from origin (NED) to the first surface, or
  // nullopt when the ray leaves the world without hitting anything.
  std::optional<double> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  // The first hit against every triangle.
  std::optional<RayHit> CastHit(const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& direction) const;
  // The first hit among the given triangles only (indices outside the scene are skipped):
  // exact where the candidates are known, e.g. the triangles a rendered pixel's neighbours saw.
  std::optional<RayHit> CastAmong(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  const int* triangles, int count) const;
  int triangle_count() const { return static_cast<int>(m_triangles.size()); }
  // D of the world's highest point (NED: the most negative vertex z; +inf for no triangles).
  // A point further above it than some distance cannot be nearer than that to anything, which
  // spares the flying simulator its per-step ray casts at altitude.
  double top_d_m() const { return m_top_d_m; }

 private:
  struct Triangle {
    Eigen::Vector3d a, e1, e2;
    int object_id;
  };
  // Distance to t along the ray, or a negative number for a miss (Möller–Trumbore).
  static double Intersect(const Triangle& t, const Eigen::Vector3d& origin,
                          const Eigen::Vector3d& direction);
  std::vector<Triangle> m_triangles;
  double m_top_d_m = std::numeric_limits<double>::infinity();
};

// Riegl LD90-3 class errors (thesis §5.4: ±5 cm accuracy, 3 cm noise): a per-unit bias drawn
// once, uniform in ±accuracy, plus white Gaussian noise per measurement; no return beyond the
// maximum range.
struct RangefinderErrorModel {
  double accuracy_m = 0.05;
  double noise_sigma_m = 0.03;
  double max_range_m = 150.0;
};

class SimulatedRangefinder {
 public:
  SimulatedRangefinder(const RangefinderErrorModel& model, std::uint32_t seed);
  // A measurement of the true range: nullopt when out of range or nothing was hit.
  std::optional<double> Measure(std::optional<double> true_range_m);
  double bias_m() const { return m_bias_m; }

 private:
  RangefinderErrorModel m_model;
  std::mt19937 m_rng;
  double m_bias_m = 0;
};

}  // namespace palace::sim
