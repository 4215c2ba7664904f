#include "palace/sim/touchdown.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "palace/core/frames.hpp"

namespace palace::sim {
namespace {

constexpr double kTdCornerRaiseM = 2.0;
constexpr double kTdFootprintTopD = -50.0;
constexpr int kTdMaxRingPoints = 64;

}  // namespace

Expected<TouchdownDetector> TouchdownDetector::Create(const World& world,
                                                      const TouchdownOptions& options) {
  for (const Eigen::Vector3d& c : options.skid_corners_body_m) {
    if (!c.allFinite()) {
      return MakeError(ErrorCode::kInvalidArgument, "touchdown: skid corners must be finite");
    }
  }
  if (options.ring_points < 3 || options.ring_points > kTdMaxRingPoints) {
    return MakeError(ErrorCode::kInvalidArgument, "touchdown: ring_points must be in [3, 64]");
  }
  if (!(options.contact_tolerance_m > 0.0) || !(options.contact_tolerance_m < 1.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "touchdown: contact_tolerance_m in (0, 1)");
  }
  if (!(options.lander.base_m > 0.0) || !std::isfinite(options.lander.base_m) ||
      !(options.lander.max_slope_rad > 0.0) || !(options.lander.max_roughness_m > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "touchdown: lander limits must be positive");
  }
  TouchdownDetector detector(world, options);
  if (detector.m_caster.triangle_count() == 0) {
    return MakeError(ErrorCode::kInvalidArgument, "touchdown: the world has no triangles");
  }
  return detector;
}

std::optional<double> TouchdownDetector::SkidClearance(const VehicleState& state) const {
  const Eigen::Matrix3d R = state.q_inertial_from_body.toRotationMatrix();
  const Eigen::Vector3d down(0, 0, 1);
  std::optional<double> best;
  for (const Eigen::Vector3d& c_body : m_options.skid_corners_body_m) {
    const Eigen::Vector3d c = state.p_inertial_m + R * c_body;
    const auto d = m_caster.Cast(c - kTdCornerRaiseM * down, down);
    if (!d) continue;
    const double clearance = *d - kTdCornerRaiseM;
    if (!best || clearance < *best) best = clearance;
  }
  return best;
}

std::array<bool, 4> TouchdownDetector::SkidContacts(const VehicleState& state) const {
  std::array<bool, 4> contact{false, false, false, false};
  const Eigen::Matrix3d R = state.q_inertial_from_body.toRotationMatrix();
  const Eigen::Vector3d down(0, 0, 1);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = state.p_inertial_m + R * m_options.skid_corners_body_m[i];
    if (m_caster.top_d_m() - c.z() > m_options.contact_tolerance_m + 0.5) continue;
    const auto d = m_caster.Cast(c - kTdCornerRaiseM * down, down);
    contact[i] = d && *d - kTdCornerRaiseM <= m_options.contact_tolerance_m;
  }
  return contact;
}

std::optional<double> TouchdownDetector::SonarHeight(const VehicleState& state) const {
  const auto d = m_caster.Cast(state.p_inertial_m, Eigen::Vector3d(0, 0, 1));
  if (!d) return std::nullopt;
  return *d - m_options.skid_corners_body_m[0].z();
}

std::optional<TouchdownReport> TouchdownDetector::Check(const VehicleState& state,
                                                        TimeUs t_us) const {
  // Every corner far above the world's highest point: no contact, and no ray cast (the
  // simulator checks at 200 Hz through the whole flight).
  const Eigen::Matrix3d R_guard = state.q_inertial_from_body.toRotationMatrix();
  double lowest_corner_d_m = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c_body : m_options.skid_corners_body_m)
    lowest_corner_d_m = std::max(lowest_corner_d_m, (state.p_inertial_m + R_guard * c_body).z());
  if (m_caster.top_d_m() - lowest_corner_d_m > m_options.contact_tolerance_m + 0.5)
    return std::nullopt;
  const auto clearance = SkidClearance(state);
  if (!clearance || *clearance > m_options.contact_tolerance_m) return std::nullopt;

  TouchdownReport report;
  report.t_us = t_us;
  report.pose.p_inertial_m = state.p_inertial_m;
  report.pose.attitude = EulerFromRInertialFromBody(state.q_inertial_from_body.toRotationMatrix());
  report.vertical_speed_mps = state.v_inertial_mps.z();

  // Footprint heights (−D) on the centre and two rings; plane h = a + b n + c e by least squares
  // (3×3 normal equations: no allocation).
  const int n_ring = m_options.ring_points;
  const double radius_m = 0.5 * m_options.lander.base_m;
  std::array<Eigen::Vector3d, 1 + 2 * kTdMaxRingPoints> pts;  // (n, e, h)
  int count = 0;
  double highest_m = -std::numeric_limits<double>::infinity();
  const auto sample = [&](double dn, double de) {
    const Eigen::Vector3d origin(state.p_inertial_m.x() + dn, state.p_inertial_m.y() + de,
                                 kTdFootprintTopD);
    const auto hit = m_caster.CastHit(origin, Eigen::Vector3d(0, 0, 1));
    if (!hit) return;
    const double h = -(kTdFootprintTopD + hit->range_m);
    pts[static_cast<std::size_t>(count++)] = {dn, de, h};
    if (h > highest_m) {
      highest_m = h;
      report.highest_object_id = hit->object_id;
    }
  };
  sample(0.0, 0.0);
  for (int ring = 1; ring <= 2; ++ring) {
    const double r = radius_m * (ring == 1 ? 1.0 : 0.5);
    for (int k = 0; k < n_ring; ++k) {
      const double a = 2.0 * kPi * k / n_ring;
      sample(r * std::cos(a), r * std::sin(a));
    }
  }
  if (count < 3) {  // off the world: nothing to stand on is a hazard
    report.hazard = true;
    return report;
  }
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d row(1.0, pts[static_cast<std::size_t>(i)].x(),
                              pts[static_cast<std::size_t>(i)].y());
    AtA += row * row.transpose();
    Atb += row * pts[static_cast<std::size_t>(i)].z();
  }
  const Eigen::Vector3d plane = AtA.ldlt().solve(Atb);
  double roughness_m = 0.0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d& p = pts[static_cast<std::size_t>(i)];
    roughness_m =
        std::max(roughness_m, std::abs(p.z() - (plane(0) + plane(1) * p.x() + plane(2) * p.y())));
  }
  report.footprint_slope_rad = std::atan(std::hypot(plane(1), plane(2)));
  report.footprint_roughness_m = roughness_m;
  report.hazard = report.footprint_slope_rad > m_options.lander.max_slope_rad ||
                  roughness_m > m_options.lander.max_roughness_m;
  return report;
}

}  // namespace palace::sim
