// Faults in flight (docs/mission.md, "Faults"), each injected into the bundled mission's glide on
// vision at 50 s (the switch to vision is at 46.4 s, the glide's last step at 55.9 s): a camera
// stall of 2 s is ridden out on dead reckoning; a laser drop-out or a stopped attitude stream
// longer than the 3 s fix gap, or blind cameras (the tracker loses the feature), is an abort on
// GPS to the rally point, with the reason named.
#include <gtest/gtest.h>

#include "bundled_mission.hpp"

namespace palace::sim_mission {
namespace {

class MissionFaults : public test::BundledMissionTest {
 protected:
  static MissionRunResult FlyWith(const sim::SensorFaults& faults) {
    MissionRunOptions o;
    o.simulation.seed = 1;
    o.simulation.faults = faults;
    o.timeout_s = 200;
    return Fly(o);
  }
};

TEST_F(MissionFaults, ACameraStallOfTwoSecondsOnVisionIsRiddenOut) {
  sim::SensorFaults f;
  f.camera_stall = {50.0, 2.0};
  const MissionRunResult r = FlyWith(f);
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard);
  EXPECT_FALSE(HasEvent(r, "abort")) << Timeline(r);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);
}

TEST_F(MissionFaults, ALaserDropOutOnVisionAbortsToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.laser_dropout = {50.0, 8.0};
  const MissionRunResult r = FlyWith(f);
  EXPECT_FALSE(r.landed) << Timeline(r);
  ASSERT_TRUE(r.aborted) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no vision fix")) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no laser range")) << Timeline(r);
}

TEST_F(MissionFaults, BlindCamerasOnVisionLoseTheFeatureAndAbortToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.camera_blind = {50.0, 8.0};
  const MissionRunResult r = FlyWith(f);
  EXPECT_FALSE(r.landed) << Timeline(r);
  ASSERT_TRUE(r.aborted) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "the tracker lost the landing site")) << Timeline(r);
}

TEST_F(MissionFaults, AStoppedAttitudeStreamOnVisionAbortsToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.state_stall = {50.0, 8.0};
  const MissionRunResult r = FlyWith(f);
  EXPECT_FALSE(r.landed) << Timeline(r);
  ASSERT_TRUE(r.aborted) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "no attitude")) << Timeline(r);
}

}  // namespace
}  // namespace palace::sim_mission
