// The flying simulator's cameras (GL): frames at the exposure times, latency on delivery only,
// auto-exposure on a dim and a bright lot.
#include <gtest/gtest.h>

#include <string>

#include "flight/flight_test_support.hpp"

namespace palace::sim {
namespace {

using testing::FlyUntil;
using testing::MakeSimulation;

World Lot(double lighting) {
  auto world = ReadWorld(std::string(PALACE_SOURCE_DIR) + "/data/worlds/parking_lot.yaml");
  EXPECT_TRUE(world);
  World w = world ? *world : World{};
  w.lighting.level = lighting;
  return w;
}

SimulationOptions Cameras(bool auto_exposure) {
  SimulationOptions o;
  o.seed = 4;
  o.start_d_m = -12.0;
  o.rig = *DefaultStereoRigOfSize(320, 240);
  o.auto_exposure.enabled = auto_exposure;
  return o;
}

// The left image's mean over the last frames after 4 s (40 frames) of hover.
double SettledMean(double lighting, bool auto_exposure, double* gain) {
  auto sim = MakeSimulation(Lot(lighting), Cameras(auto_exposure));
  if (!sim) return -1;
  double mean = 0;
  EXPECT_FALSE(FlyUntil(sim.get(), 4, [&] {
    for (const CameraFrame& f : sim->deliveries().frames) {
      mean = cv::mean(f.left)[0];
      *gain = f.exposure_gain;
    }
    return false;
  }));
  return mean;
}

TEST(SimulationCameras, AutoExposureBringsDimAndBrightLotsToTheTarget) {
  const double target = AutoExposureOptions{}.target_mean_dn;
  for (const double lighting : {0.25, 1.0}) {
    double gain_on = 0, gain_off = 0;
    const double on = SettledMean(lighting, true, &gain_on);
    const double off = SettledMean(lighting, false, &gain_off);
    std::printf(
        "[flight] lighting %.2f: mean grey %.1f DN with auto-exposure (gain %.2f), "
        "%.1f DN without\n",
        lighting, on, gain_on, off);
    EXPECT_NEAR(on, target, 0.15 * target) << "lighting " << lighting;
    EXPECT_EQ(gain_off, 1.0);
    if (lighting < 0.5) {
      EXPECT_LT(off, 0.6 * target);  // the dim lot without it
      EXPECT_GT(gain_on, 1.5);
    }
  }
}

TEST(SimulationCameras, FramesAreStampedAtExposureAndDelayedOnlyInDelivery) {
  SimulationOptions o = Cameras(true);
  o.latency.images_us = 150'000;
  auto sim = MakeSimulation(Lot(1.0), o);
  ASSERT_TRUE(sim);
  int frames = 0;
  std::int64_t last_seq = -1;
  ASSERT_FALSE(FlyUntil(sim.get(), 2, [&] {
    for (const CameraFrame& f : sim->deliveries().frames) {
      EXPECT_EQ(f.t_us % 100'000, 0) << "exposures at 10 Hz";
      EXPECT_EQ(f.t_us + o.latency.images_us, sim->t_us());
      EXPECT_EQ(f.seq, last_seq + 1);
      last_seq = f.seq;
      EXPECT_EQ(f.left.size(), cv::Size(320, 240));
      EXPECT_EQ(f.right.type(), CV_8UC1);
      ++frames;
    }
    return false;
  }));
  EXPECT_EQ(frames, 19);  // 21 exposed by t = 2 s; those after 1.85 s are still in transit
}

}  // namespace
}  // namespace palace::sim
