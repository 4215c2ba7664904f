// The MPE geometry against the simulator's (sim::TBodyFromRig, sim::PoseRig): on flat ground
// the estimate is exact, for any pose, camera pitch and rod offset, and for a laser off the
// optical axis.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "mpe_test_support.hpp"
#include "palace/mpe/view_geometry.hpp"

namespace palace::mpe {
namespace {

using test::GroundAtPixel;
using test::ObserveWithRig;
using test::PortableNormal;

sim::VehiclePose RandomPose(PortableNormal& rng) {
  sim::VehiclePose pose;
  pose.p_inertial_m = {rng.Uniform(-50, 50), rng.Uniform(-50, 50), -rng.Uniform(3, 40)};
  pose.attitude = {DegToRad(rng.Uniform(-15, 15)), DegToRad(rng.Uniform(-15, 15)),
                   rng.Uniform(-kPi, kPi)};
  return pose;
}

sim::StereoRig RandomRig(PortableNormal& rng) {
  sim::StereoRig rig = sim::DefaultStereoRig();
  rig.camera_pitch_rad = DegToRad(rng.Uniform(-90, -35));
  rig.rod_center_body_m = {rng.Uniform(-0.5, 0.5), rng.Uniform(-0.3, 0.3), rng.Uniform(0, 0.6)};
  return rig;
}

// The laser axis and the camera's rays, mapped by MpeGeometry, equal PoseRig's.
TEST(MpeSimConsistency, LaserAndRaysEqualPoseRig) {
  PortableNormal rng(7);
  const sim::StereoRig default_rig = sim::DefaultStereoRig();
  for (int trial = 0; trial < 200; ++trial) {
    const sim::StereoRig rig = trial == 0 ? default_rig : RandomRig(rng);
    const sim::VehiclePose pose = RandomPose(rng);
    const MpeGeometry g = test::GeometryOf(rig);
    const sim::PosedRig posed = sim::PoseRig(rig, pose);
    const Eigen::Matrix3d R = RInertialFromBody(pose.attitude);
    EXPECT_LT((pose.p_inertial_m + R * g.laser_origin_body_m() - posed.laser_origin_ned_m).norm(),
              1e-12);
    EXPECT_LT((R * g.laser_direction_body() - posed.laser_direction_ned).norm(), 1e-14);
    const Eigen::Vector2d q(rng.Uniform(0, 639), rng.Uniform(0, 479));
    camera::Ray ray_rig, ray_ned;
    ASSERT_TRUE(g.camera_rig().Unproject(q, &ray_rig));
    ASSERT_TRUE(posed.left.Unproject(q, &ray_ned));
    const RigidTransform& T = g.T_body_from_rig();
    EXPECT_LT((pose.p_inertial_m + R * (T * ray_rig.origin) - ray_ned.origin).norm(), 1e-12);
    EXPECT_LT((R * T.R * ray_rig.direction - ray_ned.direction).norm(), 1e-12);
  }
}

// A ground point projected through the posed left camera, the laser's true range to D = 0:
// SolveView recovers the vehicle position to 1e-9 m.
void ExpectExactRecovery(bool default_rig_only, std::uint32_t seed, const char* label) {
  PortableNormal rng(seed);
  double worst_m = 0;
  int solved = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const sim::StereoRig rig = default_rig_only ? sim::DefaultStereoRig() : RandomRig(rng);
    const sim::VehiclePose pose = RandomPose(rng);
    const Eigen::Vector3d p_landing =
        GroundAtPixel(rig, pose, {rng.Uniform(10, 629), rng.Uniform(10, 469)});
    const test::RigObservation o = ObserveWithRig(rig, pose, p_landing);
    if (!o.ok) continue;
    const ViewSolution v =
        SolveView(test::GeometryOf(rig), MpeLimits{}, o.pixel, o.range_m, pose.attitude);
    if (v.status == MpeStatus::kRayMissesGround) continue;  // grazing: refused, not wrong
    ASSERT_EQ(v.status, MpeStatus::kOk) << ToString(v.status);
    const Eigen::Vector3d p_vehicle = p_landing - v.view_inertial_m;
    worst_m = std::max(worst_m, (p_vehicle - pose.p_inertial_m).norm());
    EXPECT_NEAR(v.height.height_m, -pose.p_inertial_m.z(), 1e-9);
    ++solved;
  }
  std::printf("[mpe] %s: %d poses, worst |p - p_true| = %.3g m\n", label, solved, worst_m);
  EXPECT_GT(solved, 1500);
  EXPECT_LT(worst_m, 1e-9);
}

TEST(MpeSimConsistency, DefaultRigRecoversPositionExactly) {
  ExpectExactRecovery(true, 11, "default rig");
}

TEST(MpeSimConsistency, RandomRigsRecoverPositionExactly) {
  ExpectExactRecovery(false, 12, "random pitch and rod offset");
}

// A laser off the optical axis (beside the camera, tilted 4°): its own axis gives the height,
// and the estimate stays exact on flat ground.
TEST(MpeSimConsistency, OffsetLaserRecoversPositionExactly) {
  PortableNormal rng(13);
  const sim::StereoRig rig = sim::DefaultStereoRig();
  const Eigen::Vector3d laser_origin_rig_m(0.45, -0.05, 0.02);
  const Eigen::Vector3d laser_direction_rig =
      RotX(DegToRad(4)) * RotY(DegToRad(-2)) * Eigen::Vector3d::UnitZ();
  const MpeGeometry g =
      MpeGeometry::Create(rig.left, sim::TBodyFromRig(rig), laser_origin_rig_m, laser_direction_rig)
          .value();
  double worst_m = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const sim::VehiclePose pose = RandomPose(rng);
    const RigidTransform T = sim::TInertialFromBody(pose) * sim::TBodyFromRig(rig);
    const Eigen::Vector3d o = T * laser_origin_rig_m, d = T.R * laser_direction_rig;
    const double range_m = test::RangeToFlatGround(o, d);
    const Eigen::Vector3d p_landing =
        GroundAtPixel(rig, pose, {rng.Uniform(10, 629), rng.Uniform(10, 469)});
    const test::RigObservation obs = ObserveWithRig(rig, pose, p_landing);
    ASSERT_TRUE(obs.ok);
    const ViewSolution v = SolveView(g, MpeLimits{}, obs.pixel, range_m, pose.attitude);
    ASSERT_EQ(v.status, MpeStatus::kOk) << ToString(v.status);
    worst_m = std::max(worst_m, (p_landing - v.view_inertial_m - pose.p_inertial_m).norm());
  }
  std::printf("[mpe] offset laser: worst |p - p_true| = %.3g m\n", worst_m);
  EXPECT_LT(worst_m, 1e-9);
}

}  // namespace
}  // namespace palace::mpe
