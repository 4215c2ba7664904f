#include "palace/drivers/camera_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace palace::drivers {
namespace {

// A camera whose clock runs `drift_ppm` fast against the host's and starts `offset_us` apart,
// its frames arriving after a delay of min_delay_us plus exponential jitter (the transport:
// never early, sometimes late).
struct SyntheticCamera {
  double drift_ppm = 0;
  double offset_us = 0;        // host − camera at host time 0
  double min_delay_us = 1500;  // exposure + readout + transfer of the fastest frame
  double jitter_mean_us = 800;
  std::mt19937 rng{7};

  // Camera stamp (ns) of an exposure at host time t_us, and that frame's host arrival.
  std::uint64_t CameraNs(double t_us) const {
    return static_cast<std::uint64_t>(
        std::llround((t_us - offset_us) * (1 + drift_ppm * 1e-6) * 1e3));
  }
  TimeUs Arrival(double t_us) {
    std::exponential_distribution<double> jitter(1.0 / jitter_mean_us);
    return static_cast<TimeUs>(std::llround(t_us + min_delay_us + jitter(rng)));
  }
};

TEST(CameraClock, MapsToTheLowerEnvelopeNotTheMeanArrival) {
  auto clock = CameraClock::Create({});
  ASSERT_TRUE(clock);
  SyntheticCamera cam;
  cam.offset_us = -1.7e15;  // a wall-clock camera stamp against CLOCK_MONOTONIC
  double worst_us = 0;
  for (int i = 0; i < 600; ++i) {  // 60 s at 10 Hz
    const double t_us = 1e9 + i * 1e5;
    const TimeUs mapped = clock->Add(cam.CameraNs(t_us), cam.Arrival(t_us));
    // Mapped stamps sit min_delay_us after exposure (latency_us 0: the envelope cannot see
    // the fastest frame's own delay); after the first 5 s, within 250 µs of it (the
    // lowest of 64 arrivals of 800 µs mean jitter; 156 µs the worst of 200 seeds).
    if (i >= 50)
      worst_us =
          std::max(worst_us, std::abs(static_cast<double>(mapped) - t_us - cam.min_delay_us));
  }
  EXPECT_LT(worst_us, 250.0);
  EXPECT_NEAR(clock->drift_ppm(), 0.0, 20.0);
  EXPECT_EQ(clock->counts().resets, 0);
  EXPECT_EQ(clock->counts().samples, 600);
  // The arrivals' residual above the fit is the jitter (mean 800 µs).
  EXPECT_NEAR(clock->counts().residual.mean_us(), 800.0, 150.0);
}

TEST(CameraClock, TracksDriftAndSubtractsAKnownLatency) {
  CameraClockOptions options;
  options.latency_us = 1500;
  auto clock = CameraClock::Create(options);
  ASSERT_TRUE(clock);
  SyntheticCamera cam;
  cam.drift_ppm = 80;  // a poor crystal: 80 µs a second, 8 ms a hundred seconds
  cam.offset_us = 12345;
  double worst_us = 0;
  for (int i = 0; i < 2000; ++i) {  // 200 s
    const double t_us = 5e8 + i * 1e5;
    const TimeUs mapped = clock->Add(cam.CameraNs(t_us), cam.Arrival(t_us));
    if (i >= 300) worst_us = std::max(worst_us, std::abs(static_cast<double>(mapped) - t_us));
  }
  // Host seconds per camera second less one: −80 ppm of the camera's rate, near enough.
  EXPECT_NEAR(clock->drift_ppm(), -80.0, 10.0);  // 3.8 ppm the worst of 200 seeds
  EXPECT_LT(worst_us, 300.0);                    // 194 µs the worst of 200 seeds
}

TEST(CameraClock, ACameraClockThatRestartsStartsTheEstimateAfresh) {
  auto clock = CameraClock::Create({});
  ASSERT_TRUE(clock);
  SyntheticCamera cam;
  cam.jitter_mean_us = 100;
  for (int i = 0; i < 50; ++i)
    (void)clock->Add(cam.CameraNs(1e8 + i * 1e5), cam.Arrival(1e8 + i * 1e5));
  // The camera rebooted: its counter starts again near 0.
  cam.offset_us = 1e8 + 50 * 1e5;
  const double t_us = 1e8 + 50 * 1e5;
  const TimeUs mapped = clock->Add(cam.CameraNs(t_us), cam.Arrival(t_us));
  EXPECT_EQ(clock->counts().resets, 1);
  EXPECT_NEAR(static_cast<double>(mapped), t_us + cam.min_delay_us, 1000.0);
  EXPECT_EQ(clock->size(), 1);
}

TEST(CameraClock, BadOptionsAreNamed) {
  CameraClockOptions o;
  o.window = 1;
  EXPECT_FALSE(CameraClock::Create(o));
  o = {};
  o.latency_us = -1;
  EXPECT_FALSE(CameraClock::Create(o));
  o = {};
  o.max_drift_ppm = std::nan("");
  EXPECT_FALSE(CameraClock::Create(o));
}

}  // namespace
}  // namespace palace::drivers
