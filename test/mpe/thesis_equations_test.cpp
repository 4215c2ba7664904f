// The general solver against the thesis's own equations, written out here as printed, for
// the case they were derived for: a pinhole camera at the body origin with the laser on its
// optical axis (§2.3.2, eqs. 2.6–2.13), and the landing procedure's eqs. 2.8, 3.1–3.5.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mpe_test_support.hpp"
#include "palace/mpe/view_geometry.hpp"
#include "palace/mpe/waypoint_geometry.hpp"

namespace palace::mpe {
namespace {

constexpr double kF = 520.0, kCx = 319.5, kCy = 239.5;
constexpr int kWidthPx = 640, kHeightPx = 480;

camera::CahvorModel Pinhole() {
  camera::CahvorIntrinsics in;
  in.fx_px = in.fy_px = kF;
  in.cx_px = kCx;
  in.cy_px = kCy;
  return camera::CahvorModel::FromIntrinsics(in, RigidTransform{}, {kWidthPx, kHeightPx});
}

// Eq. 2.9 as printed: camera → helicopter.
Eigen::Matrix3d Eq29(double tc) {
  Eigen::Matrix3d M;
  M << 0, std::sin(tc), std::cos(tc), 1, 0, 0, 0, std::cos(tc), -std::sin(tc);
  return M;
}

// Eq. 2.11 as printed, with element (2, 3) corrected to cφ sθ sψ − sφ cψ
// (docs/conventions.md: printed with +, E is not a rotation).
Eigen::Matrix3d Eq211(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta),
               cp = std::cos(psi), sp = std::sin(psi);
  Eigen::Matrix3d E;
  E << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,  //
      ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,   //
      -st, sf * ct, cf * ct;
  return E;
}

struct ThesisView {
  Eigen::Vector3d view_inertial_m;
  double Z_i;
};

// Eqs. 2.6, 2.7, 2.12, 2.13 for pixel (x_img, y_img) relative to the image centre.
ThesisView ThesisMpe(double x_img, double y_img, double D_r, double phi, double theta, double psi,
                     double tc) {
  const double s = std::sin(theta), c = std::cos(theta), sf = std::sin(phi), cf = std::cos(phi);
  const double Z_i = -D_r * (s * std::cos(tc) + cf * c * std::sin(tc));  // eq. 2.13
  const double bracket = -s * (std::cos(tc) + y_img / kF * std::sin(tc)) + c * sf * x_img / kF +
                         c * cf * (-std::sin(tc) + y_img / kF * std::cos(tc));  // eq. 2.12
  const double Z_f = Z_i / bracket;
  const Eigen::Vector3d P_c(x_img / kF * Z_f, y_img / kF * Z_f, Z_f);  // eqs. 2.6, 2.7
  return {Eq211(phi, theta, psi) * Eq29(tc) * P_c, Z_i};
}

TEST(MpeThesisEquations, GeneralSolverEqualsEqs26To213ForPinholeAtBodyOrigin) {
  test::PortableNormal rng(21);
  double worst_rel = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double tc = DegToRad(rng.Uniform(-90, -30));
    const EulerAngles a{DegToRad(rng.Uniform(-12, 12)), DegToRad(rng.Uniform(-12, 12)),
                        rng.Uniform(-kPi, kPi)};
    const double D_r = rng.Uniform(3, 60);
    const Eigen::Vector2d q(rng.Uniform(0, kWidthPx - 1), rng.Uniform(0, kHeightPx - 1));
    const MpeGeometry g =
        MpeGeometry::Create(Pinhole(), RigidTransform{RBodyFromCamera(tc), Eigen::Vector3d::Zero()})
            .value();
    const ViewSolution v = SolveView(g, MpeLimits{}, q, D_r, a);
    const ThesisView t =
        ThesisMpe(q.x() - kCx, q.y() - kCy, D_r, a.roll_rad, a.pitch_rad, a.yaw_rad, tc);
    if (v.status == MpeStatus::kRayMissesGround || v.status == MpeStatus::kLaserMissesGround)
      continue;  // near the horizon, where eq. 2.12's solution is ill-conditioned
    ASSERT_EQ(v.status, MpeStatus::kOk) << ToString(v.status);
    EXPECT_NEAR(v.height.height_m, t.Z_i, 1e-12 * D_r);  // eq. 2.13
    worst_rel = std::max(worst_rel,
                         (v.view_inertial_m - t.view_inertial_m).norm() / t.view_inertial_m.norm());
    EXPECT_NEAR(v.view_inertial_m.z(), t.Z_i, 1e-9 * D_r);  // the feature at the spot's height
  }
  std::printf("[mpe] eqs. 2.6-2.13: worst relative view-vector difference %.3g\n", worst_rel);
  EXPECT_LT(worst_rel, 1e-11);
}

TEST(MpeThesisEquations, Eq213LevelReducesToRightTriangle) {
  const double tc = DegToRad(-60), D_r = 13.0;
  const MpeGeometry g =
      MpeGeometry::Create(Pinhole(), RigidTransform{RBodyFromCamera(tc), Eigen::Vector3d::Zero()})
          .value();
  const HeightSolution h = HeightAboveLaserSpot(g, MpeLimits{}, D_r, EulerAngles{0, 0, 0.7});
  ASSERT_EQ(h.status, MpeStatus::kOk);
  EXPECT_NEAR(h.height_m, -std::sin(tc) * D_r, 1e-12);  // §2.3.2 after eq. 2.13
}

TEST(MpeThesisEquations, Eq28FocalLengthFromFieldOfView) {
  const double fov = 2 * std::atan(320.0 / 520.0);
  EXPECT_NEAR(FocalLengthFromFov(640, fov), 520.0, 1e-9);
}

// Eq. 3.1 (its θ is roll, φ pitch; waypoint_geometry.hpp): equal to the exact height (eq.
// 2.13) when roll or pitch is zero, within D sin|pitch| cos θc (1 − cos roll) otherwise.
TEST(MpeThesisEquations, Eq31HeightMatchesExactHeight) {
  test::PortableNormal rng(31);
  double worst_m = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const double tc = DegToRad(rng.Uniform(-90, -30)), R = rng.Uniform(2, 100);
    const double roll = DegToRad(rng.Uniform(-10, 10)), pitch = DegToRad(rng.Uniform(-10, 10));
    const double thesis = R * std::cos(kPi / 2 + tc + pitch) * std::cos(roll);  // as printed
    EXPECT_NEAR(HeightAboveGroundEq31(R, tc, roll, pitch), thesis, 1e-12 * R);
    const MpeGeometry g =
        MpeGeometry::Create(Pinhole(), RigidTransform{RBodyFromCamera(tc), Eigen::Vector3d::Zero()})
            .value();
    MpeLimits limits;
    limits.min_height_m = 0;
    for (const EulerAngles& a : {EulerAngles{0, pitch, 0.3}, EulerAngles{roll, 0, -1.0}}) {
      const HeightSolution h = HeightAboveLaserSpot(g, limits, R, a);
      if (h.status != MpeStatus::kOk) continue;
      EXPECT_NEAR(h.height_m, HeightAboveGroundEq31(R, tc, a.roll_rad, a.pitch_rad), 1e-12 * R);
    }
    const HeightSolution h = HeightAboveLaserSpot(g, limits, R, EulerAngles{roll, pitch, 0});
    if (h.status != MpeStatus::kOk) continue;
    const double diff = std::abs(h.height_m - HeightAboveGroundEq31(R, tc, roll, pitch));
    EXPECT_LE(diff, R * std::abs(std::sin(pitch)) * std::cos(tc) * (1 - std::cos(roll)) + 1e-12);
    worst_m = std::max(worst_m, diff / R);
  }
  std::printf("[mpe] eq. 3.1 vs exact, |roll|, |pitch| <= 10 deg: worst %.3g of the range\n",
              worst_m);
}

// Eqs. 3.2, 3.3: as printed with x easting (sin ψ) and y northing (cos ψ); and from the
// waypoint, a level vehicle's optical axis meets the ground at the site.
TEST(MpeThesisEquations, Eqs32And33ViewpointSeesTheSiteAtTheImageCentre) {
  test::PortableNormal rng(32);
  for (int trial = 0; trial < 200; ++trial) {
    const double tc = DegToRad(rng.Uniform(-85, -20)), H = rng.Uniform(3, 60),
                 psi = rng.Uniform(-kPi, kPi);
    const Eigen::Vector2d site(rng.Uniform(-100, 100), rng.Uniform(-100, 100));  // north, east
    const Eigen::Vector2d w = ViewpointNorthEast(site, H, psi, tc);
    const double x_easting = site.y(), y_northing = site.x();
    EXPECT_NEAR(w.y(), x_easting - H * std::sin(psi) * std::tan(kPi / 2 + tc), 1e-9);   // 3.2
    EXPECT_NEAR(w.x(), y_northing - H * std::cos(psi) * std::tan(kPi / 2 + tc), 1e-9);  // 3.3
    const Eigen::Vector3d axis =
        RInertialFromBody({0, 0, psi}) * RBodyFromCamera(tc) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d hit = Eigen::Vector3d(w.x(), w.y(), -H) + (H / axis.z()) * axis;
    EXPECT_NEAR(hit.x(), site.x(), 1e-9);
    EXPECT_NEAR(hit.y(), site.y(), 1e-9);
  }
}

// Eqs. 3.4, 3.5 as printed; eq. 3.5 and the exact widths against the pinhole's image corners
// cast onto the ground from a level vehicle.
TEST(MpeThesisEquations, Eqs34And35FootprintOfAPinhole) {
  const double ah = 2 * std::atan(0.5 * kWidthPx / kF), av = 2 * std::atan(0.5 * kHeightPx / kF);
  for (const double tc_deg : {-90.0, -75.0, -60.0, -45.0, -30.0}) {
    const double tc = DegToRad(tc_deg), H = 12.0;
    const GroundFootprint f = ViewFootprint(H, tc, ah, av);
    EXPECT_NEAR(f.width_m, 2 * H * std::tan(ah / 2) * std::cos(kPi / 2 + tc - av / 2),
                1e-12);  // 3.4
    EXPECT_NEAR(f.length_m, H * (std::tan(kPi / 2 + tc + av / 2) - std::tan(kPi / 2 + tc - av / 2)),
                1e-9);  // 3.5
    // The image's corners (pixel edges at −0.5 and W − 0.5) on the ground.
    const MpeGeometry g =
        MpeGeometry::Create(Pinhole(), RigidTransform{RBodyFromCamera(tc), Eigen::Vector3d::Zero()})
            .value();
    const auto ground = [&](double x, double y) {
      camera::Ray r;
      EXPECT_TRUE(g.camera_rig().Unproject({x, y}, &r));
      const Eigen::Vector3d d = g.T_body_from_rig().R * r.direction;
      return Eigen::Vector3d((H / d.z()) * d);
    };
    const Eigen::Vector3d near_left = ground(-0.5, kHeightPx - 0.5);
    const Eigen::Vector3d near_right = ground(kWidthPx - 0.5, kHeightPx - 0.5);
    EXPECT_NEAR((near_right - near_left).norm(), f.near_width_m, 1e-9);
    if (tc + av / 2 < 0) {
      const Eigen::Vector3d far_left = ground(-0.5, -0.5);
      const Eigen::Vector3d far_right = ground(kWidthPx - 0.5, -0.5);
      EXPECT_NEAR((far_right - far_left).norm(), f.far_width_m, 1e-9);
      EXPECT_NEAR(far_left.x() - near_left.x(), f.length_m, 1e-9);
    } else {
      EXPECT_TRUE(std::isinf(f.length_m));
      EXPECT_TRUE(std::isinf(f.far_width_m));
    }
    std::printf(
        "[mpe] theta_c %5.1f deg at 12 m: eq. 3.4 w %.2f m, exact near/far width "
        "%.2f / %.2f m, eq. 3.5 l %.2f m\n",
        tc_deg, f.width_m, f.near_width_m, f.far_width_m, f.length_m);
  }
}

}  // namespace
}  // namespace palace::mpe
