// Shared by the MPE tests: truth from the simulator's rig (sim::PoseRig), portable noise.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

#include "palace/mpe/view_geometry.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::mpe::test {

// Normal draws that are the same on every standard library (mt19937's sequence is fixed by the
// standard; std::normal_distribution is not): Box–Muller on the raw bits.
class PortableNormal {
 public:
  explicit PortableNormal(std::uint32_t seed) : m_engine(seed) {}
  double Unit() { return static_cast<double>(m_engine()) * (1.0 / 4294967296.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  double Normal() {
    const double u = (static_cast<double>(m_engine()) + 0.5) * (1.0 / 4294967296.0);
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * Unit());
  }

 private:
  std::mt19937 m_engine;
};

// Distance along a ray (unit direction) to the flat ground D = 0; NaN when it never gets there.
inline double RangeToFlatGround(const Eigen::Vector3d& origin_ned_m,
                                const Eigen::Vector3d& direction_ned) {
  const double s = -origin_ned_m.z() / direction_ned.z();
  return s > 0 ? s : std::nan("");
}

// What the posed rig sees of a ground point: the left pixel and the laser's true range to D = 0.
struct RigObservation {
  bool ok = false;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double range_m = 0;
};

inline RigObservation ObserveWithRig(const sim::StereoRig& rig, const sim::VehiclePose& pose,
                                     const Eigen::Vector3d& p_ground_ned_m) {
  const sim::PosedRig posed = sim::PoseRig(rig, pose);
  RigObservation o;
  o.range_m = RangeToFlatGround(posed.laser_origin_ned_m, posed.laser_direction_ned);
  const camera::ImageSize size = posed.left.size();
  o.ok = posed.left.Project(p_ground_ned_m, &o.pixel) && std::isfinite(o.range_m) &&
         o.pixel.x() >= 0 && o.pixel.y() >= 0 && o.pixel.x() <= size.width_px - 1.0 &&
         o.pixel.y() <= size.height_px - 1.0;
  return o;
}

// The ground point (D = 0) seen at a pixel of the posed left camera.
inline Eigen::Vector3d GroundAtPixel(const sim::StereoRig& rig, const sim::VehiclePose& pose,
                                     const Eigen::Vector2d& pixel) {
  const sim::PosedRig posed = sim::PoseRig(rig, pose);
  camera::Ray ray;
  if (!posed.left.Unproject(pixel, &ray)) return Eigen::Vector3d::Constant(std::nan(""));
  return ray.origin + RangeToFlatGround(ray.origin, ray.direction) * ray.direction;
}

inline MpeGeometry GeometryOf(const sim::StereoRig& rig) {
  return MpeGeometry::Create(rig.left, sim::TBodyFromRig(rig)).value();
}

}  // namespace palace::mpe::test
