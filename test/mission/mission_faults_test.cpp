// Faults in flight (docs/mission.md, "Faults"), each injected into the bundled mission's glide on
// vision at 50 s (the switch to vision is at 46.4 s, the glide's last step at 55.9 s): a camera
// stall of 2 s is ridden out on dead reckoning; a laser drop-out or a stopped attitude stream
// longer than the 3 s fix gap, or blind cameras (the tracker loses the feature), is an abort on
// GPS to the rally point, with the reason named. A GPS jump while the centring is still on GPS
// is corrected from the image.
#include <gtest/gtest.h>

#include "bundled_mission.hpp"

namespace palace::sim_mission {
namespace {

class MissionFaults : public test::BundledMissionTest {
 protected:
  static MissionRunResult FlyWith(const sim::SensorFaults& faults, int max_recentres = 3) {
    MissionRunOptions o;
    o.simulation.seed = 1;
    o.simulation.faults = faults;
    o.manager.max_recentres = max_recentres;
    o.timeout_s = 200;
    return Fly(o);
  }
};

// The GPS jumps 5 m north just after the survey picture (45.4 s): the centring, on GPS, arrives
// metres from the site's viewpoint, and the laser spot misses the site. The image shows by how
// much; the centring moves the vehicle by it and lands. Without the move it is an abort.
TEST_F(MissionFaults, AGpsJumpDuringTheCentringIsCorrectedFromTheImage) {
  sim::SensorFaults f;
  f.gps_step = {45.41, 100.0};
  f.gps_step_m = Eigen::Vector3d(5.0, 0.0, 0.0);
  const MissionRunResult r = FlyWith(f);
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_TRUE(HasEvent(r, "the laser spot is")) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);

  const MissionRunResult without = FlyWith(f, 0);
  EXPECT_FALSE(without.landed) << Timeline(without);
  EXPECT_TRUE(HasEvent(without, "the laser never met the site's plane")) << Timeline(without);
}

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
