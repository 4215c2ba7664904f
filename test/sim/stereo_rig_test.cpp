#include "palace/sim/stereo_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "palace/camera/model_io.hpp"
#include "palace/sim/rangefinder.hpp"

namespace palace::sim {
namespace {

TEST(StereoRig, DefaultIsTheThesisRod) {
  const StereoRig rig = DefaultStereoRig();
  EXPECT_NEAR(rig.baseline_m(), 1.0, 1e-12);
  EXPECT_EQ(rig.left.size().width_px, 640);
  EXPECT_EQ(rig.right.size().height_px, 480);
  EXPECT_NEAR(rig.camera_pitch_rad, DegToRad(-60), 1e-12);
  EXPECT_TRUE(rig.left.Validate());
  EXPECT_TRUE(rig.right.Validate());
}

TEST(StereoRig, StraightDownHoverPutsTheRodAcrossTheBody) {
  StereoRig rig = DefaultStereoRig();
  rig.camera_pitch_rad = DegToRad(-90);
  VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(5, -3, -12);
  const PosedRig posed = PoseRig(rig, pose);
  // Looking down; the rod along body y = east at zero yaw, centred on the body.
  EXPECT_NEAR((posed.left.A() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((posed.left.C() - Eigen::Vector3d(5, -3.5, -12)).norm(), 0, 1e-12);
  EXPECT_NEAR((posed.right.C() - Eigen::Vector3d(5, -2.5, -12)).norm(), 0, 1e-12);
  // Image x (H's direction) runs east as well, image y (V) south: camera x = body y.
  Eigen::Vector2d q;
  ASSERT_TRUE(posed.left.Project(Eigen::Vector3d(5, -3.5 + 1.0, 0), &q));
  EXPECT_GT(q.x(), 320);
  ASSERT_TRUE(posed.left.Project(Eigen::Vector3d(5 + 1.0, -3.5, 0), &q));
  EXPECT_LT(q.y(), 240);  // north = body forward = the top of the image
}

TEST(StereoRig, LaserRangeObeysEquation213) {
  // Eq. 2.13: the height of the camera above the ground is D_r (sin θ cos θc + cos φ cos θ
  // sin θc) with a minus sign, for the laser on the left optical axis.
  const StereoRig rig = DefaultStereoRig();
  VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(0, 0, -12);
  pose.attitude = {DegToRad(4), DegToRad(-3), DegToRad(35)};
  const PosedRig posed = PoseRig(rig, pose);
  const WorldRayCaster caster(World{});
  auto range = caster.Cast(posed.laser_origin_ned_m, posed.laser_direction_ned);
  ASSERT_TRUE(range);
  const double th = pose.attitude.pitch_rad, ph = pose.attitude.roll_rad;
  const double thc = rig.camera_pitch_rad;
  const double z_i =
      -*range * (std::sin(th) * std::cos(thc) + std::cos(ph) * std::cos(th) * std::sin(thc));
  EXPECT_NEAR(z_i, -posed.laser_origin_ned_m.z(), 1e-9);
}

TEST(StereoRig, ImpossiblePosesNameTheComponent) {
  VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(0, 0, 3);
  auto underground = ValidatePose(pose);
  ASSERT_FALSE(underground);
  EXPECT_NE(underground.error().message.find("D = 3"), std::string::npos);
  pose.p_inertial_m = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, -5);
  auto nan = ValidatePose(pose);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("N must be finite"), std::string::npos);
  pose.p_inertial_m = Eigen::Vector3d(0, 0, -5);
  pose.attitude.pitch_rad = DegToRad(95);
  auto pitch = ValidatePose(pose);
  ASSERT_FALSE(pitch);
  EXPECT_NE(pitch.error().message.find("pitch"), std::string::npos);
  pose.attitude.pitch_rad = 0;
  EXPECT_TRUE(ValidatePose(pose));
  EXPECT_FALSE(ValidateCameraPitch(DegToRad(-100)));
}

TEST(StereoRig, ReadsModelFilesAndRefusesAStackedPair) {
  const auto dir = std::filesystem::temp_directory_path() / "palace_rig_test";
  std::filesystem::create_directories(dir);
  const StereoRig rig = DefaultStereoRig();
  const std::string left = (dir / "left.cahvor").string(), right = (dir / "right.cahvor").string();
  ASSERT_TRUE(camera::WriteCameraModel(rig.left, left));
  ASSERT_TRUE(camera::WriteCameraModel(rig.right, right));
  auto read = ReadStereoRig(left, right, DegToRad(-45));
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_NEAR(read->baseline_m(), 1.0, 1e-6);
  EXPECT_NEAR(read->camera_pitch_rad, DegToRad(-45), 1e-12);
  // The right camera 1 m below the left one: not a side-by-side pair.
  RigidTransform down;
  down.t = Eigen::Vector3d(0, 1, 0);
  ASSERT_TRUE(camera::WriteCameraModel(TransformModel(rig.left, down), right));
  auto stacked = ReadStereoRig(left, right, DegToRad(-45));
  ASSERT_FALSE(stacked);
  EXPECT_NE(stacked.error().message.find("side by side"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace palace::sim
