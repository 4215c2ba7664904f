// Thesis §3.4: attitude that reaches the estimator 0.25 s after it was measured. Stamped at the
// source and interpolated at the exposure time, it costs latency and no accuracy; combined
// with the image as it arrives (the original system), it costs position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <utility>

#include "mpe_test_support.hpp"
#include "palace/mpe/monocular_estimator.hpp"

namespace palace::mpe {
namespace {

sim::VehiclePose HoverWithRollOscillation(TimeUs t_us) {
  const double t = UsToSeconds(t_us), w = 2 * kPi * 0.5;  // 5° at 0.5 Hz
  sim::VehiclePose p;
  p.p_inertial_m = {0.3 * std::sin(0.4 * t), 0.2 * std::cos(0.3 * t), -12.0};
  p.attitude = {DegToRad(5) * std::sin(w * t), DegToRad(3) * std::sin(w * t + 1.0),
                0.3 + 0.05 * std::sin(0.2 * t)};
  return p;
}

struct SyncRun {
  double rms_horizontal_m = 0, max_horizontal_m = 0, mean_latency_ms = 0;
  int estimates = 0;
  SampleCounters attitude;
};

// 20 s on a 1 ms clock: attitude at 100 Hz delivered 250 ms late, laser at 50 Hz delivered
// 5 ms late, images exposed at 10 Hz (3 ms after an attitude sample, so it is interpolated)
// whose tracked pixel is ready 30 ms after exposure. An image whose samples have not arrived
// is retried each millisecond.
SyncRun RunDelayedAttitude(bool synchronise) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimatorOptions options;
  options.synchronise = synchronise;
  MonocularEstimator est = MonocularEstimator::Create(test::GeometryOf(rig), options).value();
  const Eigen::Vector3d p_landing =
      test::GroundAtPixel(rig, HoverWithRollOscillation(0), {319.5, 239.5});
  constexpr TimeUs kAttitudeDelayUs = 250'000, kRangeDelayUs = 5'000, kTrackUs = 30'000;
  struct Pending {
    TimeUs exposure_t_us;
    Eigen::Vector2d pixel;
  };
  std::deque<Pending> pending;
  SyncRun run;
  double sum_h2 = 0, sum_latency_ms = 0;
  for (TimeUs now_us = 0; now_us <= 20'000'000; now_us += 1'000) {
    const TimeUs attitude_t_us = now_us - kAttitudeDelayUs;
    if (attitude_t_us >= 0 && attitude_t_us % 10'000 == 0) {
      EXPECT_EQ(est.AddAttitude(attitude_t_us, HoverWithRollOscillation(attitude_t_us).attitude),
                SampleInsert::kAccepted);
    }
    const TimeUs range_t_us = now_us - kRangeDelayUs;
    if (range_t_us >= 0 && range_t_us % 20'000 == 0) {
      const test::RigObservation o =
          test::ObserveWithRig(rig, HoverWithRollOscillation(range_t_us), p_landing);
      EXPECT_EQ(est.AddRange(range_t_us, o.range_m), SampleInsert::kAccepted);
    }
    const TimeUs exposure_t_us = now_us - kTrackUs;
    if (exposure_t_us >= 0 && exposure_t_us % 100'000 == 3'000) {
      const test::RigObservation o =
          test::ObserveWithRig(rig, HoverWithRollOscillation(exposure_t_us), p_landing);
      EXPECT_TRUE(o.ok);
      pending.push_back({exposure_t_us, o.pixel});
    }
    while (!pending.empty()) {
      const Pending& p = pending.front();
      const sim::VehiclePose truth = HoverWithRollOscillation(p.exposure_t_us);
      const MpeEstimate e =
          est.has_landing_point()
              ? est.Estimate(p.exposure_t_us, p.pixel, now_us)
              : est.InitialiseLandingPoint(p.exposure_t_us, p.pixel, truth.p_inertial_m, now_us);
      if (e.retry_later()) break;  // its attitude is still on the way
      const bool was_initialisation = est.has_landing_point() && run.estimates == 0 && e.valid &&
                                      e.p_inertial_m == truth.p_inertial_m;
      if (e.valid && !was_initialisation) {
        const double err = (e.p_inertial_m - truth.p_inertial_m).head<2>().norm();
        sum_h2 += err * err;
        run.max_horizontal_m = std::max(run.max_horizontal_m, err);
        sum_latency_ms += 1e-3 * static_cast<double>(e.latency_us);
        ++run.estimates;
      }
      pending.pop_front();
    }
  }
  run.rms_horizontal_m = std::sqrt(sum_h2 / run.estimates);
  run.mean_latency_ms = sum_latency_ms / run.estimates;
  run.attitude = est.attitude_history().counters();
  return run;
}

TEST(MpeTimeSync, AttitudeDelivered250msLate) {
  const SyncRun sync = RunDelayedAttitude(true);
  const SyncRun latest = RunDelayedAttitude(false);
  for (const auto& [name, r] :
       {std::pair{"synchronised", sync}, std::pair{"latest sample", latest}})
    std::printf(
        "[mpe] attitude 250 ms late, %-13s: RMS horizontal %.4f m, max %.4f m, mean "
        "latency %.0f ms, %d estimates\n",
        name, r.rms_horizontal_m, r.max_horizontal_m, r.mean_latency_ms, r.estimates);
  RecordProperty("sync_rms_horizontal_mm", std::to_string(1e3 * sync.rms_horizontal_m));
  RecordProperty("latest_rms_horizontal_mm", std::to_string(1e3 * latest.rms_horizontal_m));
  EXPECT_GT(sync.estimates, 190);
  EXPECT_GT(latest.estimates, 190);
  EXPECT_LT(sync.max_horizontal_m, 0.005);   // interpolation error only
  EXPECT_GT(latest.rms_horizontal_m, 0.25);  // the §3.4 failure, 50× the synchronised bound
  // The price of synchronising: the estimate waits for its attitude.
  EXPECT_GT(sync.mean_latency_ms, 250);
  EXPECT_LT(sync.mean_latency_ms, 260);
  EXPECT_EQ(sync.attitude.refused_gap, 0);
  EXPECT_GT(sync.attitude.refused_not_yet, 0);  // the retries, counted
}

// A dropped stretch of attitude (a lost link) makes the images inside it unusable, flagged as a
// gap, instead of bridging it.
TEST(MpeTimeSync, MissingAttitudeIsAGapNotAnEstimate) {
  const sim::StereoRig rig = sim::DefaultStereoRig();
  MonocularEstimator est = MonocularEstimator::Create(test::GeometryOf(rig)).value();
  const Eigen::Vector3d p_landing =
      test::GroundAtPixel(rig, HoverWithRollOscillation(0), {319.5, 239.5});
  for (TimeUs t = 0; t <= 700'000; t += 10'000) {  // within both rings
    if (t > 300'000 && t < 500'000) continue;      // 200 ms lost
    (void)est.AddAttitude(t, HoverWithRollOscillation(t).attitude);
    (void)est.AddRange(t,
                       test::ObserveWithRig(rig, HoverWithRollOscillation(t), p_landing).range_m);
  }
  EXPECT_EQ(est.attitude_history().counters().gaps, 1);
  const auto observe = [&](TimeUs t) {
    return test::ObserveWithRig(rig, HoverWithRollOscillation(t), p_landing).pixel;
  };
  ASSERT_TRUE(est.InitialiseLandingPoint(103'000, observe(103'000),
                                         HoverWithRollOscillation(103'000).p_inertial_m, 1)
                  .valid);
  const MpeEstimate in_gap = est.Estimate(403'000, observe(403'000), 1'000'000);
  EXPECT_FALSE(in_gap.valid);
  EXPECT_EQ(in_gap.status, MpeStatus::kAttitudeUnavailable);
  EXPECT_EQ(in_gap.attitude_query, SampleQuery::kGap);
  EXPECT_FALSE(in_gap.retry_later());
  EXPECT_EQ(est.attitude_history().counters().refused_gap, 1);
  EXPECT_TRUE(est.Estimate(603'000, observe(603'000), 1'000'000).valid);
  // Older than the history holds: refused as too old.
  const MpeEstimate ancient = est.Estimate(-500'000, observe(0), 1'000'000);
  EXPECT_EQ(ancient.attitude_query, SampleQuery::kTooOld);
}

}  // namespace
}  // namespace palace::mpe
