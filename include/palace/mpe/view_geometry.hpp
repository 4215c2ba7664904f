// The monocular position estimate's geometry (thesis §2.3.2, eqs. 2.6–2.13), generalised from
// the thesis's pinhole camera at the body origin to any central camera model at any place on
// the body, with a laser whose axis need not be the camera's.
//
// Thesis method (assumptions 1 and 2 of §2.3.2): the laser gives the distance to the ground
// point at the image centre; the tracked feature is at that point's height; so the tracked
// pixel's ray, scaled to reach that height, is the view vector camera → feature (eqs. 2.12,
// 2.13), and the vehicle is at landing point − view vector.
//
// Generalised here (frames: docs/conventions.md):
//   * the laser spot s = o_l + D_r d_l, with the laser's origin o_l and unit direction d_l in
//     the rig frame taken to the body by T_body_from_rig and to inertial axes by E (eq. 2.11):
//     its down component is the body reference point's height above the spot (eq. 2.13);
//   * the tracked pixel's ray comes from CahvorModel::Unproject (origin C, any distortion),
//     taken to inertial axes the same way, and is intersected with the horizontal plane through
//     s (assumption 2): the view vector v = o_c + t d_c (eqs. 2.6, 2.7, 2.12);
//   * v is measured from the body reference point, so p_vehicle = p_landing − v holds for the
//     point the flight controller flies, and camera and laser offsets on the body are exact.
// The only approximation left is the thesis's assumption 2 (flat ground between the laser spot
// and the feature). With the simulator's rig (laser on the left optical axis, C and A) the
// result is exact on flat ground: test/mpe/sim_consistency_test.cpp.
#pragma once

#include <Eigen/Core>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/mpe/mpe_status.hpp"

namespace palace::mpe {

// What the geometry refuses as ill-conditioned or out of the sensors' range.
struct MpeLimits {
  // The laser's valid returns (the simulator's rangefinder: max_range_m = 150 m).
  double min_range_m = 0.5;
  double max_range_m = 150.0;
  // The tracked pixel's ray and the laser must point at least this far below the horizon:
  // a plane intersection's error grows as 1 / sin(depression), without bound at grazing.
  double min_depression_rad = DegToRad(5.0);
  // The body reference point must be at least this far above the laser spot.
  double min_height_m = 0.2;

  // Finite, 0 < min_range_m < max_range_m, min_depression_rad in (0, π/2), min_height_m ≥ 0.
  Status Validate() const;
};

// The camera that tracks (its model in the rig frame), where the rig sits on the body, and the
// laser's axis in the rig frame. Immutable after Create.
class MpeGeometry {
 public:
  // The laser on the camera's optical axis: origin C, direction A (the simulator's rig,
  // sim::PoseRig's laser_origin_ned_m / laser_direction_ned).
  static Expected<MpeGeometry> Create(const camera::CahvorModel& camera_rig,
                                      const RigidTransform& T_body_from_rig);
  // A laser anywhere on the rig: origin in metres and direction (normalised here), rig frame.
  // Refuses a camera model that does not validate or has no image size, a transform that is
  // not a proper rotation (1e-9) or not finite, and a zero or non-finite laser direction.
  static Expected<MpeGeometry> Create(const camera::CahvorModel& camera_rig,
                                      const RigidTransform& T_body_from_rig,
                                      const Eigen::Vector3d& laser_origin_rig_m,
                                      const Eigen::Vector3d& laser_direction_rig);

  const camera::CahvorModel& camera_rig() const { return m_camera_rig; }
  const RigidTransform& T_body_from_rig() const { return m_T_body_from_rig; }
  const Eigen::Vector3d& laser_origin_body_m() const { return m_laser_origin_body_m; }
  const Eigen::Vector3d& laser_direction_body() const { return m_laser_direction_body; }

 private:
  camera::CahvorModel m_camera_rig;
  RigidTransform m_T_body_from_rig;
  Eigen::Vector3d m_laser_origin_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d m_laser_direction_body = Eigen::Vector3d::UnitX();
};

// The laser spot relative to the body reference point and the height it gives.
struct HeightSolution {
  MpeStatus status = MpeStatus::kOk;
  // Body reference point → laser spot, inertial (NED) axes, metres.
  Eigen::Vector3d laser_spot_inertial_m = Eigen::Vector3d::Zero();
  // Height of the body reference point above the spot's level: the spot's down component
  // (eq. 2.13, generalised; eq. 3.1's H).
  double height_m = 0;
};

// Eq. 2.13 generalised: the body's height above the laser spot for a laser range (metres,
// along the laser axis) at an attitude (eq. 2.11). Flags, in this order: kBadAttitude,
// kBadRange, kLaserMissesGround. Allocates nothing.
HeightSolution HeightAboveLaserSpot(const MpeGeometry& geometry, const MpeLimits& limits,
                                    double range_m, const EulerAngles& attitude);

// The view vector of a tracked pixel.
struct ViewSolution {
  MpeStatus status = MpeStatus::kOk;
  // Body reference point → tracked ground feature, inertial axes, metres (eqs. 2.6–2.12).
  Eigen::Vector3d view_inertial_m = Eigen::Vector3d::Zero();
  // Camera centre → feature distance along the unit ray, metres.
  double ray_range_m = 0;
  HeightSolution height;
};

// Eqs. 2.6–2.13 generalised (header comment): the view vector to the feature at pixel q of the
// camera's image (docs/conventions.md pixel convention). Flags, in this order: those of
// HeightAboveLaserSpot, kBadPixel (non-finite, outside [−0.5, W − 0.5] × [−0.5, H − 0.5], or not
// unprojectable), kRayMissesGround. Allocates nothing.
ViewSolution SolveView(const MpeGeometry& geometry, const MpeLimits& limits,
                       const Eigen::Vector2d& pixel, double range_m, const EulerAngles& attitude);
// The same with the feature's ground plane known otherwise: height_m below the body reference
// point (e.g. the landing point's depth from stereo against the navigation's), no laser.
// solution.height holds that height and a zero spot. Flags kBadAttitude, kLaserMissesGround
// (height_m below min_height_m or not finite), then as SolveView.
ViewSolution SolveViewAtHeight(const MpeGeometry& geometry, const MpeLimits& limits,
                               const Eigen::Vector2d& pixel, double height_m,
                               const EulerAngles& attitude);

}  // namespace palace::mpe
