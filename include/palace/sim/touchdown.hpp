// Touchdown of the simulated helicopter on the world's geometry: when a skid touches a surface,
// and whether the lander's footprint there is a hazard (thesis §2.1.3's slope and roughness
// limits, the LanderSpec that landing_truth.hpp judges SLAD against).
//
// Contact: each skid corner (body frame) is cast straight down (NED +D) against the world's
// triangles (WorldRayCaster, the renderer's own geometry), from 2 m above the corner so that a
// corner that went a little into a surface during the last step still finds it; contact is a
// clearance ≤ contact_tolerance_m. Footprint: the centre and two rings (radius base/2 and base/4,
// ring_points each) around the body reference point's (N, E), cast down from 50 m above ground;
// the least-squares plane through their heights gives slope and roughness exactly as
// landing_truth.hpp defines them over the footprint disk (sampled here, not rasterised).
// A hazard is slope > max_slope or roughness > max_roughness.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/vehicle_model.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

struct TouchdownOptions {
  // Skid corners relative to the body reference point, body frame (assumed RMAX-like skids:
  // 1.8 m long, 1.2 m apart, 0.9 m below the reference point).
  std::array<Eigen::Vector3d, 4> skid_corners_body_m{
      Eigen::Vector3d(0.9, -0.6, 0.9), Eigen::Vector3d(0.9, 0.6, 0.9),
      Eigen::Vector3d(-0.9, -0.6, 0.9), Eigen::Vector3d(-0.9, 0.6, 0.9)};
  LanderSpec lander;
  int ring_points = 12;  // per ring, 3 – 64
  double contact_tolerance_m = 0.01;
};

struct TouchdownReport {
  TimeUs t_us = 0;
  VehiclePose pose;
  double vertical_speed_mps = 0;  // +down at contact
  bool hazard = false;
  double footprint_slope_rad = 0;
  double footprint_roughness_m = 0;
  int highest_object_id = -1;  // object_ids.hpp id under the footprint's highest point
};

class TouchdownDetector {
 public:
  // The world must have triangles; options in range (the message names the field).
  static Expected<TouchdownDetector> Create(const World& world, const TouchdownOptions& options);

  // Smallest clearance of the skid corners above the surface below (m; negative: inside it),
  // or nullopt when no corner is over the world.
  std::optional<double> SkidClearance(const VehicleState& state) const;
  // The sonar's reading: the body reference point's height above the surface below minus the
  // skids' depth (so 0 at skid contact on flat ground), or nullopt.
  std::optional<double> SonarHeight(const VehicleState& state) const;
  // Skid switches: each corner within the contact tolerance of the surface below it (no ray
  // cast when every corner is far above the world's highest point).
  std::array<bool, 4> SkidContacts(const VehicleState& state) const;
  // A report when a skid touches, nullopt otherwise.
  std::optional<TouchdownReport> Check(const VehicleState& state, TimeUs t_us) const;

 private:
  TouchdownDetector(const World& world, const TouchdownOptions& options)
      : m_caster(world), m_options(options) {}
  WorldRayCaster m_caster;
  TouchdownOptions m_options;
};

}  // namespace palace::sim
