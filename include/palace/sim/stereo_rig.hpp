// The simulated aircraft's sensors in place: a stereo pair on a rod pitched by θc, and the
// helicopter pose that carries it (thesis §2.2 Fig. 2.12, §5.4: two 640×480 cameras on the
// ends of a 1 m rod that rotates down to 90°; a laser on the left optical axis).
//
// Frames (docs/conventions.md): the camera models are in the rig frame (the left camera's
// frame, left C = 0); eq. 2.9 maps the rig to the body; eq. 2.11 the body to inertial NED.
// The rod's centre sits at the body reference point (the thesis neglects the offset from the
// centre of gravity, §2.2); `rod_center_body_m` moves it.
#pragma once

#include <Eigen/Core>
#include <string>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

// Thesis §4.1.3 nominal: cameras 30° from vertical.
inline constexpr double kDefaultCameraPitchDeg = -60.0;

struct StereoRig {
  camera::CahvorModel left, right;                             // rig frame
  double camera_pitch_rad = DegToRad(kDefaultCameraPitchDeg);  // θc, < 0 pointing down
  Eigen::Vector3d rod_center_body_m = Eigen::Vector3d::Zero();

  // The baseline: the right camera's centre in the rig frame, metres.
  double baseline_m() const { return (right.C() - left.C()).norm(); }
};

// 640×480, fx = fy = 520 px (63° horizontal field), 1 m baseline, mild barrel distortion and a
// right camera 0.2° off parallel, so rectification is exercised as on a real rig.
StereoRig DefaultStereoRig();
// The built-in rig at another resolution of the same 4:3 field of view (focal length and
// principal point scaled, distortion unchanged): 320×240 for fast simulation. 64 – 4096 px
// wide, width:height = 4:3.
Expected<StereoRig> DefaultStereoRigOfSize(int width_px, int height_px);

// A rig from two CAHVOR (or CAHV) files in the rig frame. Refuses models without an image
// size, of different sizes, or not side by side (baseline not along the left camera's x within
// 30°), naming the file.
Expected<StereoRig> ReadStereoRig(const std::string& left_path, const std::string& right_path,
                                  double camera_pitch_rad);

struct VehiclePose {
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();  // body reference point, NED
  EulerAngles attitude;                                    // eq. 2.11
};

// NaN/inf components, |roll| or |pitch| ≥ 90°, and bodies at or below the ground (D ≥ 0) are
// refused; the message names the component ("pose: D = 3 m is underground").
Status ValidatePose(const VehiclePose& pose);
// ValidatePose, and a body the cameras can see the world from: north and east within the
// ground's extent plus its own size on each side (the rig looks 30° ahead, so a vehicle may
// stand outside the lot looking in), at most 10 ground sizes up. A pose beyond renders sky
// alone (a black image) and is refused instead.
Status ValidatePoseOverWorld(const VehiclePose& pose, const World& world);
Status ValidateCameraPitch(double camera_pitch_rad);

RigidTransform TBodyFromRig(const StereoRig& rig);
RigidTransform TInertialFromBody(const VehiclePose& pose);

// A model (vectors in frame b) expressed in frame a: C' = R C + t; A, H, V, O rotated.
camera::CahvorModel TransformModel(const camera::CahvorModel& model_b,
                                   const RigidTransform& T_a_from_b);

struct PosedRig {
  camera::CahvorModel left, right;                          // inertial NED
  Eigen::Vector3d laser_origin_ned_m, laser_direction_ned;  // the left optical axis (C, A)
};
PosedRig PoseRig(const StereoRig& rig, const VehiclePose& pose);

}  // namespace palace::sim
