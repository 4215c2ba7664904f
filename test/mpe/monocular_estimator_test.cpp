// MonocularEstimator: open-loop accuracy with sensor noise, re-initialisation continuity
// (§3.3), bad inputs flagged, no allocation per frame.
#include "palace/mpe/monocular_estimator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "heap_count.hpp"
#include "mpe_test_support.hpp"

namespace palace::mpe {
namespace {

using test::ObserveWithRig;
using test::PortableNormal;

MonocularEstimator MakeEstimator(const sim::StereoRig& rig, MonocularEstimatorOptions o = {}) {
  return MonocularEstimator::Create(test::GeometryOf(rig), o).value();
}

struct NoiseCase {
  double pixel_px, range_m, attitude_rad;
};
struct ErrorStats {
  double rms_horizontal_m = 0, rms_vertical_m = 0, max_horizontal_m = 0;
  int frames = 0;
};

// Hover at 12 m (thesis §4.2.1's open-loop test), ±3° of roll and pitch, ±0.3 m of position
// jitter, the landing point at the nominal image centre and initialised exactly (true GPS,
// noise-free frame); then 4000 frames with the true pixel, range and attitude plus noise.
ErrorStats OpenLoopHover(const NoiseCase& noise, std::uint32_t seed) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  PortableNormal truth_rng(seed), noise_rng(seed + 1000);
  sim::VehiclePose nominal;
  nominal.p_inertial_m = {0, 0, -12};
  nominal.attitude.yaw_rad = 0.4;
  const Eigen::Vector3d p_landing = test::GroundAtPixel(rig, nominal, {319.5, 239.5});
  const test::RigObservation o0 = ObserveWithRig(rig, nominal, p_landing);
  EXPECT_TRUE(est.AddAttitude(0, nominal.attitude) == SampleInsert::kAccepted);
  EXPECT_TRUE(est.AddRange(0, o0.range_m) == SampleInsert::kAccepted);
  EXPECT_TRUE(est.InitialiseLandingPoint(0, o0.pixel, nominal.p_inertial_m, 0).valid);
  ErrorStats s;
  double sum_h2 = 0, sum_v2 = 0;
  for (int k = 1; k <= 4000; ++k) {
    const TimeUs t_us = k * 100'000;
    sim::VehiclePose pose = nominal;
    pose.p_inertial_m += Eigen::Vector3d(truth_rng.Uniform(-0.3, 0.3), truth_rng.Uniform(-0.3, 0.3),
                                         truth_rng.Uniform(-0.3, 0.3));
    pose.attitude.roll_rad += DegToRad(truth_rng.Uniform(-3, 3));
    pose.attitude.pitch_rad += DegToRad(truth_rng.Uniform(-3, 3));
    const test::RigObservation o = ObserveWithRig(rig, pose, p_landing);
    EXPECT_TRUE(o.ok);
    EulerAngles measured = pose.attitude;
    measured.roll_rad += noise.attitude_rad * noise_rng.Normal();
    measured.pitch_rad += noise.attitude_rad * noise_rng.Normal();
    measured.yaw_rad += noise.attitude_rad * noise_rng.Normal();
    const double range_m = o.range_m + noise.range_m * noise_rng.Normal();
    const Eigen::Vector2d pixel =
        o.pixel + noise.pixel_px * Eigen::Vector2d(noise_rng.Normal(), noise_rng.Normal());
    (void)est.AddAttitude(t_us, measured);
    (void)est.AddRange(t_us, range_m);
    const MpeEstimate e = est.Estimate(t_us, pixel, t_us + 5'000);
    EXPECT_TRUE(e.valid) << ToString(e.status);
    EXPECT_EQ(e.t_us, t_us);
    EXPECT_EQ(e.latency_us, 5'000);
    const Eigen::Vector3d err = e.p_inertial_m - pose.p_inertial_m;
    sum_h2 += err.head<2>().squaredNorm();
    sum_v2 += err.z() * err.z();
    s.max_horizontal_m = std::max(s.max_horizontal_m, err.head<2>().norm());
    ++s.frames;
  }
  s.rms_horizontal_m = std::sqrt(sum_h2 / s.frames);
  s.rms_vertical_m = std::sqrt(sum_v2 / s.frames);
  return s;
}

TEST(MonocularEstimator, OpenLoopHoverAt12mWithNoise) {
  const double px = 0.3, laser = 0.03, att = DegToRad(0.1);
  const struct {
    const char* name;
    NoiseCase noise;
  } cases[] = {{"noise-free", {0, 0, 0}},
               {"pixel 0.3 px only", {px, 0, 0}},
               {"laser 3 cm only", {0, laser, 0}},
               {"attitude 0.1 deg only", {0, 0, att}},
               {"all", {px, laser, att}}};
  ErrorStats all;
  for (const auto& c : cases) {
    const ErrorStats s = OpenLoopHover(c.noise, 41);
    std::printf(
        "[mpe] open loop at 12 m, %-22s: RMS horizontal %.4f m, vertical %.4f m, "
        "max horizontal %.4f m (%d frames)\n",
        c.name, s.rms_horizontal_m, s.rms_vertical_m, s.max_horizontal_m, s.frames);
    ::testing::Test::RecordProperty(std::string("rms_horizontal_mm ") + c.name,
                                    std::to_string(1e3 * s.rms_horizontal_m));
    if (c.noise.pixel_px == 0 && c.noise.range_m == 0 && c.noise.attitude_rad == 0) {
      EXPECT_LT(s.max_horizontal_m, 1e-9);
    }
    all = s;
  }
  // Requirement M5's target is 3 cm RMS; 0.1° on each attitude axis alone gives about as much
  // at 14 m slant range (docs/mpe.md), so the bound asserted is the budget's, with margin.
  EXPECT_LT(all.rms_horizontal_m, 0.045);
}

// §3.3: re-initialised on a new landing point, the output continues without a jump.
TEST(MonocularEstimator, ReinitialisationKeepsTheOutputContinuous) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  MonocularEstimator old_only = MakeEstimator(rig);  // stays on the first point throughout
  const auto pose_at = [](double t_s) {
    sim::VehiclePose p;  // a descent along a glide slope with attitude oscillations
    p.p_inertial_m = {0.6 * t_s, 0.2 * t_s, -20 + 0.9 * t_s};
    p.attitude = {DegToRad(4) * std::sin(2.1 * t_s), DegToRad(3) * std::sin(1.3 * t_s + 0.5),
                  0.25 + 0.02 * t_s};
    return p;
  };
  const Eigen::Vector3d gps_bias_m(1.2, -0.8, 0.3);  // the estimate is offset, consistently
  const Eigen::Vector3d p_a = test::GroundAtPixel(rig, pose_at(0), {330, 250});
  const Eigen::Vector3d p_b = p_a + Eigen::Vector3d(1.5, -1.0, 0);  // SLAD's new choice
  Eigen::Vector3d previous_m = Eigen::Vector3d::Zero(), previous_true_m = previous_m;
  double worst_step_excess_m = -1e9, worst_vs_old_m = 0;
  const int reinit_frame = 50;
  for (int k = 0; k <= 100; ++k) {
    const TimeUs t_us = k * 100'000;
    const sim::VehiclePose pose = pose_at(UsToSeconds(t_us));
    const test::RigObservation oa = ObserveWithRig(rig, pose, p_a);
    const test::RigObservation ob = ObserveWithRig(rig, pose, p_b);
    ASSERT_TRUE(oa.ok && ob.ok) << "frame " << k;
    for (MonocularEstimator* e : {&est, &old_only}) {
      ASSERT_EQ(e->AddAttitude(t_us, pose.attitude), SampleInsert::kAccepted);
      ASSERT_EQ(e->AddRange(t_us, oa.range_m), SampleInsert::kAccepted);
    }
    MpeEstimate out, ref;
    if (k == 0) {
      out = est.InitialiseLandingPoint(t_us, oa.pixel, pose.p_inertial_m + gps_bias_m, t_us);
      ref = old_only.InitialiseLandingPoint(t_us, oa.pixel, pose.p_inertial_m + gps_bias_m, t_us);
    } else {
      out = k == reinit_frame ? est.ReinitialiseLandingPoint(t_us, oa.pixel, ob.pixel, t_us)
                              : est.Estimate(t_us, k < reinit_frame ? oa.pixel : ob.pixel, t_us);
      ref = old_only.Estimate(t_us, oa.pixel, t_us);
    }
    ASSERT_TRUE(out.valid && ref.valid) << "frame " << k << ": " << ToString(out.status);
    if (k > 0) {
      const double step = (out.p_inertial_m - previous_m).norm();
      const double true_step = (pose.p_inertial_m - previous_true_m).norm();
      worst_step_excess_m = std::max(worst_step_excess_m, step - true_step);
    }
    worst_vs_old_m = std::max(worst_vs_old_m, (out.p_inertial_m - ref.p_inertial_m).norm());
    if (k == reinit_frame) {
      // The new point is placed from the current estimate, so it carries the same offset.
      EXPECT_LT((est.landing_point_inertial_m() - (p_b + gps_bias_m)).norm(), 1e-9);
    }
    previous_m = out.p_inertial_m;
    previous_true_m = pose.p_inertial_m;
  }
  std::printf(
      "[mpe] re-initialisation: output step - true step <= %.3g m; "
      "|estimate - old-point estimate| <= %.3g m\n",
      worst_step_excess_m, worst_vs_old_m);
  EXPECT_LT(worst_step_excess_m, 1e-9);
  EXPECT_LT(worst_vs_old_m, 1e-9);
}

TEST(MonocularEstimator, FailedReinitialisationKeepsTheLandingPoint) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  sim::VehiclePose pose;
  pose.p_inertial_m = {0, 0, -12};
  const Eigen::Vector3d p_a = test::GroundAtPixel(rig, pose, {320, 240});
  const test::RigObservation o = ObserveWithRig(rig, pose, p_a);
  (void)est.AddAttitude(0, pose.attitude);
  (void)est.AddRange(0, o.range_m);
  ASSERT_TRUE(est.InitialiseLandingPoint(0, o.pixel, pose.p_inertial_m, 0).valid);
  const Eigen::Vector3d before = est.landing_point_inertial_m();
  const MpeEstimate e = est.ReinitialiseLandingPoint(0, o.pixel, {-5, 240}, 0);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.status, MpeStatus::kBadPixel);
  EXPECT_EQ(est.landing_point_inertial_m(), before);
}

// Every bad input is an invalid estimate with its reason and a NaN position.
TEST(MonocularEstimator, BadInputsAreFlagged) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  sim::VehiclePose pose;
  pose.p_inertial_m = {0, 0, -12};
  const Eigen::Vector3d p_a = test::GroundAtPixel(rig, pose, {320, 240});
  const test::RigObservation o = ObserveWithRig(rig, pose, p_a);
  const auto expect_flag = [](const MpeEstimate& e, MpeStatus status, const char* what) {
    EXPECT_FALSE(e.valid) << what;
    EXPECT_EQ(e.status, status) << what << ": " << ToString(e.status);
    EXPECT_TRUE(e.p_inertial_m.array().isNaN().all()) << what;
  };
  expect_flag(est.Estimate(0, o.pixel, 0), MpeStatus::kNoLandingPoint, "no landing point");
  expect_flag(est.InitialiseLandingPoint(0, o.pixel, pose.p_inertial_m, 0),
              MpeStatus::kAttitudeUnavailable, "no samples");
  (void)est.AddAttitude(0, pose.attitude);
  (void)est.AddRange(0, o.range_m);
  expect_flag(est.InitialiseLandingPoint(0, o.pixel, Eigen::Vector3d(0, std::nan(""), 0), 0),
              MpeStatus::kBadPosition, "NaN GPS");
  EXPECT_FALSE(est.has_landing_point());
  ASSERT_TRUE(est.InitialiseLandingPoint(0, o.pixel, pose.p_inertial_m, 0).valid);

  for (const Eigen::Vector2d& q : {Eigen::Vector2d(-0.6, 240), Eigen::Vector2d(639.6, 240),
                                   Eigen::Vector2d(320, 479.6), Eigen::Vector2d(std::nan(""), 1)})
    expect_flag(est.Estimate(0, q, 0), MpeStatus::kBadPixel, "pixel outside");
  EXPECT_TRUE(est.Estimate(0, {-0.5, -0.5}, 0).valid);  // the image's corner is inside

  // The sensor limits: AddRange refuses and counts, SolveView flags.
  for (const double r : {std::nan(""), -1.0, 0.3, 151.0, std::numeric_limits<double>::infinity()})
    EXPECT_EQ(est.AddRange(10'000, r), SampleInsert::kInvalid) << r;
  EXPECT_EQ(est.range_history().counters().invalid, 5);
  const MpeGeometry g = test::GeometryOf(rig);
  for (const double r : {std::nan(""), -1.0, 0.3, 151.0})
    EXPECT_EQ(SolveView(g, MpeLimits{}, o.pixel, r, pose.attitude).status, MpeStatus::kBadRange);
  EXPECT_EQ(SolveView(g, MpeLimits{}, o.pixel, o.range_m, EulerAngles{0, std::nan(""), 0}).status,
            MpeStatus::kBadAttitude);
  EXPECT_EQ(est.AddAttitude(10'000, EulerAngles{std::nan(""), 0, 0}), SampleInsert::kInvalid);

  // Nose up 40°: the -60° camera looks 20° down; the image's top row (≈ 24° above the axis)
  // looks above the horizon.
  const EulerAngles nose_up{0, DegToRad(40), 0};
  EXPECT_EQ(SolveView(g, MpeLimits{}, {320, 0}, 30, nose_up).status, MpeStatus::kRayMissesGround);
  EXPECT_EQ(SolveView(g, MpeLimits{}, {320, 470}, 30, nose_up).status, MpeStatus::kOk);
  // Nose up 58°: the laser 2° below the horizon, under the 5° limit.
  EXPECT_EQ(SolveView(g, MpeLimits{}, {320, 470}, 100, EulerAngles{0, DegToRad(58), 0}).status,
            MpeStatus::kLaserMissesGround);
}

// The laser gate (docs/mpe.md, "The laser gate"): with the site far from the image centre the
// laser spot, on the optical axis, lies elsewhere; on a car roof its height puts the estimate
// metres off (assumption 2 broken). The landing point placed on the site's plane from stereo is
// exact; the gate refuses the spot off the feature, and a spot whose height is not the
// expected one; it passes the spot on the feature's flat ground.
TEST(MonocularEstimator, TheLaserGateRefusesASpotOffTheLandingPlane) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  sim::VehiclePose pose;
  pose.p_inertial_m = {0, 0, -12};
  const sim::PosedRig posed = sim::PoseRig(rig, pose);
  const double roof_range_m = test::RangeToFlatGround(
      posed.laser_origin_ned_m + Eigen::Vector3d(0, 0, 1.5), posed.laser_direction_ned);
  const Eigen::Vector3d site = test::GroundAtPixel(rig, pose, {500, 60});  // top right
  const test::RigObservation o = ObserveWithRig(rig, pose, site);
  ASSERT_TRUE(o.ok);
  const Eigen::Vector3d gps_error_m(0.4, -0.3, 0.8);  // the picture's navigation error
  (void)est.AddAttitude(0, pose.attitude);
  (void)est.AddRange(0, roof_range_m);

  // Placed on the laser (the thesis) the landing point is off by the roof's height × the slope;
  // on the site's plane from stereo (in the same navigation frame) it is exact.
  MonocularEstimator thesis = MakeEstimator(rig);
  (void)thesis.AddAttitude(0, pose.attitude);
  (void)thesis.AddRange(0, roof_range_m);
  ASSERT_TRUE(thesis.InitialiseLandingPoint(0, o.pixel, pose.p_inertial_m + gps_error_m, 0).valid);
  EXPECT_GT((thesis.landing_point_inertial_m() - (site + gps_error_m)).head<2>().norm(), 1.0);
  const MpeEstimate placed = est.InitialiseLandingPointOnGround(
      0, o.pixel, pose.p_inertial_m + gps_error_m, site.z() + gps_error_m.z(), 0);
  ASSERT_TRUE(placed.valid) << ToString(placed.status);
  EXPECT_TRUE(placed.height_from_prior);
  EXPECT_LT((est.landing_point_inertial_m() - (site + gps_error_m)).norm(), 1e-9);

  // Without a gate the roof's range makes an estimate metres off; the gate refuses it.
  const MpeEstimate ungated = est.Estimate(0, o.pixel, 0);
  ASSERT_TRUE(ungated.valid);
  EXPECT_GT((ungated.p_inertial_m - (pose.p_inertial_m + gps_error_m)).head<2>().norm(), 1.0);
  LaserGate near;
  near.spot_near_feature = true;
  const MpeEstimate refused = est.Estimate(0, o.pixel, 0, near);
  EXPECT_FALSE(refused.valid);
  EXPECT_EQ(refused.status, MpeStatus::kLaserOffLandingPlane);

  // Over the site (the feature at the image centre, the spot on its flat ground) it passes and
  // is exact; a spot on a box there, 1.5 m off the expected height, is refused.
  sim::VehiclePose over = pose;
  over.p_inertial_m.head<2>() += (site - test::GroundAtPixel(rig, pose, {320, 240})).head<2>();
  const test::RigObservation c = ObserveWithRig(rig, over, site);
  ASSERT_TRUE(c.ok);
  (void)est.AddAttitude(100'000, over.attitude);
  (void)est.AddRange(100'000, c.range_m);
  near.expected_height_m = 12.0;
  const MpeEstimate passed = est.Estimate(100'000, c.pixel, 100'000, near);
  ASSERT_TRUE(passed.valid) << ToString(passed.status);
  EXPECT_LT((passed.p_inertial_m - (over.p_inertial_m + gps_error_m)).norm(), 1e-6);
  near.expected_height_m = 13.5;
  EXPECT_EQ(est.Estimate(100'000, c.pixel, 100'000, near).status, MpeStatus::kLaserOffLandingPlane);
}

TEST(MonocularEstimator, CreateRefusesBadGeometryAndOptions) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  camera::CahvorModel no_size = rig.left;
  no_size.set_size({});
  EXPECT_FALSE(MpeGeometry::Create(no_size, sim::TBodyFromRig(rig)).has_value());
  RigidTransform skewed = sim::TBodyFromRig(rig);
  skewed.R(0, 1) += 1e-3;
  EXPECT_FALSE(MpeGeometry::Create(rig.left, skewed).has_value());
  RigidTransform mirrored = sim::TBodyFromRig(rig);
  mirrored.R.col(0) *= -1;
  EXPECT_FALSE(MpeGeometry::Create(rig.left, mirrored).has_value());
  EXPECT_FALSE(MpeGeometry::Create(rig.left, sim::TBodyFromRig(rig), Eigen::Vector3d::Zero(),
                                   Eigen::Vector3d::Zero())
                   .has_value());
  MonocularEstimatorOptions o;
  o.limits.min_range_m = 200;  // above max_range_m
  EXPECT_FALSE(MonocularEstimator::Create(test::GeometryOf(rig), o).has_value());
  o = {};
  o.attitude_history.capacity = 0;
  const auto bad = MonocularEstimator::Create(test::GeometryOf(rig), o);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("attitude history"), std::string::npos);
  o = {};
  o.laser_trust_radius_m = -1;
  EXPECT_FALSE(MonocularEstimator::Create(test::GeometryOf(rig), o).has_value());
  o = {};
  o.laser_gate_fraction = 1.5;
  EXPECT_FALSE(MonocularEstimator::Create(test::GeometryOf(rig), o).has_value());
}

// The per-frame path (samples in, estimate out) allocates nothing after Create.
TEST(MonocularEstimator, PerFramePathAllocatesNothing) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MakeEstimator(rig);
  sim::VehiclePose pose;
  pose.p_inertial_m = {0, 0, -12};
  const Eigen::Vector3d p_a = test::GroundAtPixel(rig, pose, {320, 240});
  const test::RigObservation o = ObserveWithRig(rig, pose, p_a);
  (void)est.AddAttitude(0, pose.attitude);
  (void)est.AddRange(0, o.range_m);
  ASSERT_TRUE(est.InitialiseLandingPoint(0, o.pixel, pose.p_inertial_m, 0).valid);
  int valid = 0;
  tools::StartCountingAllocations();
  for (int k = 1; k <= 2000; ++k) {  // wraps the 256-sample attitude ring several times
    const TimeUs t_us = k * 10'000;
    (void)est.AddAttitude(t_us, pose.attitude);
    (void)est.AddAttitude(t_us - 5'000, pose.attitude);  // out of order
    if (k % 5 == 0) (void)est.AddRange(t_us, o.range_m);
    const MpeEstimate e = est.Estimate(t_us - 63'000, o.pixel, t_us);  // bracketed by both
    valid += e.valid ? 1 : 0;
    (void)est.Estimate(t_us + 1'000'000, o.pixel, t_us);  // refused: not yet available
  }
  const long allocations = tools::StopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(valid, 1900);
}

}  // namespace
}  // namespace palace::mpe
