// The simulator tests' reference scene: one box on the ground, and the analytic answer for a
// ray through it (shared by the renderer, post-warp and ray-caster tests).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "palace/camera/ray.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/world.hpp"

namespace palace::test {

// A 1.2 × 0.8 × 0.5 m box at (1, 2) m north-east, turned 30°, on bare ground.
inline sim::World OneBoxWorld() {
  sim::World world;
  sim::BoxSpec box;
  box.center_ne_m = Eigen::Vector2d(1.0, 2.0);
  box.heading_rad = DegToRad(30);
  box.size_m = Eigen::Vector3d(1.2, 0.8, 0.5);
  world.boxes.push_back(box);
  return world;
}

// Where a ray from above meets the box's top plane and the ground, analytically.
struct BoxRayTruth {
  double top_range_m;     // distance to the top face's plane, D = −height
  double margin_px;       // distance inside (> 0) or outside (< 0) the top face's outline,
                          // in pixels at focal length focal_px
  double ground_range_m;  // distance to the ground plane, D = 0
  bool ground_clear;      // the ground point is more than 2 m from the box (not occluded)
};

inline BoxRayTruth AnalyseBoxRay(const sim::BoxSpec& box, const camera::Ray& ray, double focal_px) {
  const Eigen::Vector2d along(std::cos(box.heading_rad), std::sin(box.heading_rad));
  const Eigen::Vector2d across(-along.y(), along.x());
  BoxRayTruth t{};
  t.top_range_m = (-box.size_m.z() - ray.origin.z()) / ray.direction.z();
  const Eigen::Vector2d local =
      (ray.origin + t.top_range_m * ray.direction).head<2>() - box.center_ne_m;
  t.margin_px = std::min(0.5 * box.size_m.x() - std::abs(local.dot(along)),
                         0.5 * box.size_m.y() - std::abs(local.dot(across))) *
                focal_px / t.top_range_m;
  t.ground_range_m = -ray.origin.z() / ray.direction.z();
  t.ground_clear =
      ((ray.origin + t.ground_range_m * ray.direction).head<2>() - box.center_ne_m).norm() > 2.0;
  return t;
}

}  // namespace palace::test
