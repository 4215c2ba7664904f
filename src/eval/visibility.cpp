#include "palace/eval/visibility.hpp"

#include <algorithm>

namespace palace::eval {

bool InsideImage(const Eigen::Vector2d& q_px, const camera::ImageSize& size, double border_px) {
  return q_px.x() >= border_px && q_px.y() >= border_px &&
         q_px.x() <= size.width_px - 1 - border_px && q_px.y() <= size.height_px - 1 - border_px;
}

bool SeesPoint(const camera::CahvorModel& camera, const sim::WorldRayCaster& caster,
               const Eigen::Vector3d& p_ned_m, double border_px) {
  Eigen::Vector2d q_px;
  if (!camera.Project(p_ned_m, &q_px) || !InsideImage(q_px, camera.size(), border_px)) return false;
  const Eigen::Vector3d d_ned_m = p_ned_m - camera.C();
  const auto hit_m = caster.Cast(camera.C(), d_ned_m.normalized());
  return !(hit_m && *hit_m < d_ned_m.norm() - kHiddenToleranceM);
}

double StereoBorderPx(int widest_window_px, int pyramid_level) {
  // (Written as the campaign always computed it, so that its records stay bit for bit.)
  return (2.0 + 0.5 * widest_window_px) * static_cast<double>(1 << pyramid_level);
}

}  // namespace palace::eval
