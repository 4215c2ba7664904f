// The eval tests' scene: one 1 × 1 × 0.5 m box at the origin, the default rig's cameras
// (at 320 × 240) straight down at it from 20 m, and their points by exact ray casts (what the
// renderer's point image holds, without GL).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>

#include "palace/core/frames.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/world.hpp"

namespace palace::eval::test {

inline sim::World BoxWorld() {
  sim::World world;
  sim::BoxSpec box;
  box.size_m = Eigen::Vector3d(1.0, 1.0, 0.5);  // far above the 0.15 m roughness limit
  world.boxes.push_back(box);
  return world;
}

// The stereo pair 20 m above the origin looking straight down: an 8 m grid round the box and
// every footprint on it (1.5 m more) lie well inside both 24 × 18 m views.
inline sim::PosedRig NadirRig() {
  auto rig = sim::DefaultStereoRigOfSize(320, 240);
  sim::StereoRig r = *rig;
  r.camera_pitch_rad = DegToRad(-90.0);
  sim::VehiclePose pose;
  pose.p_inertial_m = Eigen::Vector3d(0.0, 0.0, -20.0);
  return sim::PoseRig(r, pose);
}

inline sim::TruthGrid GridAroundBox(double size_m) {
  sim::TruthGrid grid;
  grid.size_m = size_m;
  grid.cell_m = 0.05;
  return grid;
}

// The CV_32FC3 NED point of every pixel of a posed camera (NaN where a ray meets nothing).
inline cv::Mat PointImage(const camera::CahvorModel& camera, const sim::WorldRayCaster& caster) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat points(camera.size().height_px, camera.size().width_px, CV_32FC3,
                 cv::Scalar(nan, nan, nan));
  for (int y = 0; y < points.rows; ++y) {
    for (int x = 0; x < points.cols; ++x) {
      camera::Ray ray;
      if (!camera.Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const auto t_m = caster.Cast(ray.origin, ray.direction);
      if (!t_m) continue;
      const Eigen::Vector3d p = ray.origin + *t_m * ray.direction;
      points.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                             static_cast<float>(p.z()));
    }
  }
  return points;
}

}  // namespace palace::eval::test
