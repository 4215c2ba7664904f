#include "palace/mpe/view_geometry.hpp"

#include <cmath>
#include <string>

namespace palace::mpe {

Status MpeLimits::Validate() const {
  if (!(std::isfinite(min_range_m) && std::isfinite(max_range_m) && min_range_m > 0 &&
        min_range_m < max_range_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe limits: need 0 < min_range_m < max_range_m, finite");
  if (!(min_depression_rad > 0 && min_depression_rad < DegToRad(90)))
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe limits: min_depression_rad must be in (0, pi/2)");
  if (!(std::isfinite(min_height_m) && min_height_m >= 0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe limits: min_height_m must be finite and >= 0");
  return Status::Ok();
}

Expected<MpeGeometry> MpeGeometry::Create(const camera::CahvorModel& camera_rig,
                                          const RigidTransform& T_body_from_rig) {
  return Create(camera_rig, T_body_from_rig, camera_rig.C(), camera_rig.A());
}

Expected<MpeGeometry> MpeGeometry::Create(const camera::CahvorModel& camera_rig,
                                          const RigidTransform& T_body_from_rig,
                                          const Eigen::Vector3d& laser_origin_rig_m,
                                          const Eigen::Vector3d& laser_direction_rig) {
  PALACE_RETURN_IF_ERROR(camera_rig.Validate());
  if (!camera_rig.size().known())
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe geometry: the camera model has no image size (needed to refuse "
                     "pixels outside the image)");
  const Eigen::Matrix3d& R = T_body_from_rig.R;
  if (!R.allFinite() || !T_body_from_rig.t.allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      R.determinant() < 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe geometry: T_body_from_rig must be finite with a proper rotation");
  const double laser_norm = laser_direction_rig.norm();
  if (!laser_origin_rig_m.allFinite() || !std::isfinite(laser_norm) || laser_norm < 1e-12)
    return MakeError(ErrorCode::kInvalidArgument,
                     "mpe geometry: the laser origin must be finite and its direction non-zero");
  MpeGeometry g;
  g.m_camera_rig = camera_rig;
  g.m_T_body_from_rig = T_body_from_rig;
  g.m_laser_origin_body_m = T_body_from_rig * laser_origin_rig_m;
  g.m_laser_direction_body = R * (laser_direction_rig / laser_norm);
  return g;
}

namespace {

bool AttitudeIsFinite(const EulerAngles& a) {
  return std::isfinite(a.roll_rad) && std::isfinite(a.pitch_rad) && std::isfinite(a.yaw_rad);
}

bool PixelInImage(const Eigen::Vector2d& q, const camera::ImageSize& size) {
  // Pixel centres at integers: the image covers [−0.5, W − 0.5] (docs/conventions.md).
  return q.allFinite() && q.x() >= -0.5 && q.y() >= -0.5 &&
         q.x() <= static_cast<double>(size.width_px) - 0.5 &&
         q.y() <= static_cast<double>(size.height_px) - 0.5;
}

HeightSolution SolveHeight(const MpeGeometry& g, const MpeLimits& limits, double range_m,
                           const Eigen::Matrix3d& R_inertial_from_body) {
  HeightSolution h;
  const Eigen::Vector3d d_inertial = R_inertial_from_body * g.laser_direction_body();
  // Down component of a unit vector = sine of its depression below the horizon.
  if (!(d_inertial.z() >= std::sin(limits.min_depression_rad))) {
    h.status = MpeStatus::kLaserMissesGround;
    return h;
  }
  h.laser_spot_inertial_m = R_inertial_from_body * g.laser_origin_body_m() + range_m * d_inertial;
  h.height_m = h.laser_spot_inertial_m.z();
  if (!(h.height_m >= limits.min_height_m)) h.status = MpeStatus::kLaserMissesGround;
  return h;
}

}  // namespace

HeightSolution HeightAboveLaserSpot(const MpeGeometry& geometry, const MpeLimits& limits,
                                    double range_m, const EulerAngles& attitude) {
  HeightSolution h;
  if (!AttitudeIsFinite(attitude)) {
    h.status = MpeStatus::kBadAttitude;
    return h;
  }
  if (!(range_m >= limits.min_range_m && range_m <= limits.max_range_m)) {  // NaN fails too
    h.status = MpeStatus::kBadRange;
    return h;
  }
  return SolveHeight(geometry, limits, range_m, RInertialFromBody(attitude));
}

namespace {

// Eqs. 2.6–2.12 once the feature plane's depth below the body (v->height) is known.
void SolveRay(const MpeGeometry& geometry, const MpeLimits& limits, const Eigen::Vector2d& pixel,
              const EulerAngles& attitude, ViewSolution* v) {
  const camera::CahvorModel& camera = geometry.camera_rig();
  camera::Ray ray_rig;
  if (!PixelInImage(pixel, camera.size()) || !camera.Unproject(pixel, &ray_rig)) {
    v->status = MpeStatus::kBadPixel;
    return;
  }
  // Rig → body (T_body_from_rig, eq. 2.9 for a pitched rig) → inertial axes (eq. 2.11),
  // origin kept at the body reference point.
  const Eigen::Matrix3d R_inertial_from_body = RInertialFromBody(attitude);
  const RigidTransform& T_body_from_rig = geometry.T_body_from_rig();
  const Eigen::Vector3d origin_inertial_m =
      R_inertial_from_body * (T_body_from_rig * ray_rig.origin);
  const Eigen::Vector3d d_inertial = R_inertial_from_body * (T_body_from_rig.R * ray_rig.direction);
  if (!(d_inertial.z() >= std::sin(limits.min_depression_rad))) {
    v->status = MpeStatus::kRayMissesGround;
    return;
  }
  // Assumption 2: the feature is at the laser spot's height. Eq. 2.12 solved for the ray's
  // scale (Z_f there; the distance along the unit ray here).
  v->ray_range_m = (v->height.height_m - origin_inertial_m.z()) / d_inertial.z();
  if (!(v->ray_range_m > 0)) {  // the camera is below the plane (a camera far below the body)
    v->status = MpeStatus::kRayMissesGround;
    return;
  }
  v->view_inertial_m = origin_inertial_m + v->ray_range_m * d_inertial;
}

}  // namespace

ViewSolution SolveView(const MpeGeometry& geometry, const MpeLimits& limits,
                       const Eigen::Vector2d& pixel, double range_m, const EulerAngles& attitude) {
  ViewSolution v;
  v.height = HeightAboveLaserSpot(geometry, limits, range_m, attitude);
  v.status = v.height.status;
  if (v.status == MpeStatus::kOk) SolveRay(geometry, limits, pixel, attitude, &v);
  return v;
}

ViewSolution SolveViewAtHeight(const MpeGeometry& geometry, const MpeLimits& limits,
                               const Eigen::Vector2d& pixel, double height_m,
                               const EulerAngles& attitude) {
  ViewSolution v;
  v.height.height_m = height_m;
  if (!AttitudeIsFinite(attitude))
    v.status = MpeStatus::kBadAttitude;
  else if (!(height_m >= limits.min_height_m) || !std::isfinite(height_m))
    v.status = MpeStatus::kLaserMissesGround;
  v.height.status = v.status;
  if (v.status == MpeStatus::kOk) SolveRay(geometry, limits, pixel, attitude, &v);
  return v;
}

}  // namespace palace::mpe
