// Faults in flight (docs/mission.md, "Faults"), each injected into the bundled mission's glide on
// vision at 50 s (the switch to vision is at 46.4 s, the glide's last step at 55.9 s): a camera
// stall of 2 s is ridden out on dead reckoning; a laser drop-out or a stopped attitude stream
// longer than the 3 s fix gap, or blind cameras (the tracker loses the feature), is an abort on
// GPS to the rally point, with the reason named. A GPS jump while the centring is still on GPS
// is corrected from the image.
#include <gtest/gtest.h>

#include <initializer_list>

#include "bundled_mission.hpp"

namespace palace::sim_mission {
namespace {

class MissionFaults : public test::BundledMissionTest {
 protected:
  static MissionRunOptions Options() {
    MissionRunOptions o;
    o.simulation.seed = 1;
    o.timeout_s = 200;
    return o;
  }
  static MissionRunResult FlyWith(const sim::SensorFaults& faults, int max_recentres = 3) {
    MissionRunOptions o = Options();
    o.simulation.faults = faults;
    o.manager.max_recentres = max_recentres;
    return Fly(o);
  }
  // The fault leads to an abort on GPS to the rally point, its reason naming each of `why`.
  static void ExpectAbortOnGps(const MissionRunResult& r, std::initializer_list<const char*> why) {
    EXPECT_FALSE(r.landed) << Timeline(r);
    ASSERT_TRUE(r.aborted) << Timeline(r);
    for (const char* text : why)
      EXPECT_TRUE(HasEvent(r, text)) << text << "\n" << Timeline(r);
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
  ExpectAbortOnGps(FlyWith(f), {"no vision fix", "no laser range"});
}

TEST_F(MissionFaults, BlindCamerasOnVisionLoseTheFeatureAndAbortToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.camera_blind = {50.0, 8.0};
  ExpectAbortOnGps(FlyWith(f), {"the tracker lost the landing site"});
}

TEST_F(MissionFaults, AStoppedAttitudeStreamOnVisionAbortsToTheRallyPointOnGps) {
  sim::SensorFaults f;
  f.state_stall = {50.0, 8.0};
  ExpectAbortOnGps(FlyWith(f), {"no attitude"});
}

// The operator aborts in the glide on vision (52 s, the switch at 46.5 s): the descent is
// reversed on vision to where GPS was left, then GPS takes the vehicle to the rally point.
TEST_F(MissionFaults, AnOperatorAbortOnVisionReversesTheDescentOnVisionThenFliesOnGps) {
  MissionRunOptions o = Options();
  o.commands = {{52.0, mission::Command::kAbort}};
  const MissionRunResult r = Fly(o);
  ExpectAbortOnGps(r, {"reversing the descent on vision", "back where GPS was left"});
  if (::testing::Test::HasFatalFailure()) return;
  double reverse_from = -1, climb_from = -1;
  for (const auto& [t, phase] : r.phases) {
    if (phase == "abort_reverse") reverse_from = t;
    if (phase == "abort_climb") climb_from = t;
  }
  ASSERT_GT(reverse_from, 0) << Timeline(r);
  std::printf("[mission] operator abort at 52 s: reversed on vision %.1f–%.1f s\n%s", reverse_from,
              climb_from, Timeline(r).c_str());
  EXPECT_GT(climb_from, reverse_from + 2) << Timeline(r);  // it flew back before the climb
  // At the end of the reversal the vehicle is back near the height where GPS was left (12 m).
  for (const Eigen::Vector4d& p : r.track) {
    if (p[0] >= climb_from - 0.25 && p[0] < climb_from + 0.25) {
      EXPECT_NEAR(p[3], 12.0, 1.5) << "t " << p[0];
    }
  }
}

}  // namespace
}  // namespace palace::sim_mission
