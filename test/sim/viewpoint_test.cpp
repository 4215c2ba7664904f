// Viewpoints in world files: parsing, validation messages that name the field, round trip, and
// the bundled parking lot's nominal view.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>

#include "palace/core/frames.hpp"
#include "palace/sim/world.hpp"
#include "worlds_dir.hpp"

namespace palace::sim {
namespace {

using test::kWorldsDir;

TEST(Viewpoint, ParsesEveryField) {
  auto w = ParseWorld(
      "viewpoints:\n"
      "  - {name: a, position_ned_m: [1, 2, -12], attitude_deg: [5, -10, 90],"
      " camera_pitch_deg: -90}\n",
      "vp.yaml");
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_EQ(w->viewpoints.size(), 1u);
  const ViewpointSpec& v = w->viewpoints[0];
  EXPECT_EQ(v.name, "a");
  EXPECT_EQ(v.position_ned_m, Eigen::Vector3d(1, 2, -12));
  EXPECT_NEAR(v.attitude.roll_rad, DegToRad(5), 1e-15);
  EXPECT_NEAR(v.attitude.pitch_rad, DegToRad(-10), 1e-15);
  EXPECT_NEAR(v.attitude.yaw_rad, DegToRad(90), 1e-15);
  EXPECT_NEAR(v.camera_pitch_rad, DegToRad(-90), 1e-15);
}

TEST(Viewpoint, AttitudeAndCameraPitchDefault) {
  auto w = ParseWorld("viewpoints:\n  - {name: a, position_ned_m: [0, 0, -10]}\n", "vp.yaml");
  ASSERT_TRUE(w) << w.error().message;
  const ViewpointSpec& v = w->viewpoints.at(0);
  EXPECT_EQ(v.attitude.roll_rad, 0.0);
  EXPECT_EQ(v.attitude.pitch_rad, 0.0);
  EXPECT_EQ(v.attitude.yaw_rad, 0.0);
  EXPECT_NEAR(v.camera_pitch_rad, DegToRad(-60), 1e-15);  // thesis §4.1.3: 30° from vertical
}

TEST(Viewpoint, RoundTripsThroughYaml) {
  World w;
  w.name = "vp";
  ViewpointSpec a;
  a.name = "nominal";
  a.position_ned_m = {-6.928, 1.5, -12};
  a.attitude = {DegToRad(2.5), DegToRad(-3), DegToRad(-170)};
  a.camera_pitch_rad = DegToRad(-90);
  ViewpointSpec b;
  b.name = "two words";
  b.position_ned_m = {0, 0, -30};
  w.viewpoints = {a, b};
  const std::string yaml = ToYaml(w);
  auto again = ParseWorld(yaml, "round trip");
  ASSERT_TRUE(again) << again.error().message << "\n" << yaml;
  ASSERT_EQ(again->viewpoints.size(), 2u);
  const ViewpointSpec& a2 = again->viewpoints[0];
  EXPECT_EQ(a2.name, "nominal");
  EXPECT_LT((a2.position_ned_m - a.position_ned_m).norm(), 1e-12);
  EXPECT_NEAR(a2.attitude.roll_rad, a.attitude.roll_rad, 1e-12);
  EXPECT_NEAR(a2.attitude.pitch_rad, a.attitude.pitch_rad, 1e-12);
  EXPECT_NEAR(a2.attitude.yaw_rad, a.attitude.yaw_rad, 1e-12);
  EXPECT_NEAR(a2.camera_pitch_rad, a.camera_pitch_rad, 1e-12);
  EXPECT_EQ(again->viewpoints[1].name, "two words");
  EXPECT_EQ(ToYaml(*again), yaml);
}

TEST(Viewpoint, FindViewpointByName) {
  auto w = ReadWorld(kWorldsDir + "/parking_lot.yaml");
  ASSERT_TRUE(w) << w.error().message;
  const ViewpointSpec* nominal = FindViewpoint(*w, "nominal");
  ASSERT_NE(nominal, nullptr);
  EXPECT_EQ(nominal->name, "nominal");
  EXPECT_NE(FindViewpoint(*w, "open_stalls"), nullptr);
  EXPECT_EQ(FindViewpoint(*w, "absent"), nullptr);
}

// The left camera's pixel of a world point: a pinhole of the default rig's 520 px at the body
// point (the 0.5 m offset to the left camera is well inside the test's margins).
Eigen::Vector3d PixelAndDepth(const ViewpointSpec& v, const Eigen::Vector3d& p_ned) {
  const Eigen::Matrix3d R = RInertialFromBody(v.attitude) * RBodyFromCamera(v.camera_pitch_rad);
  const Eigen::Vector3d p_camera = R.transpose() * (p_ned - v.position_ned_m);
  return {520 * p_camera.x() / p_camera.z() + 319.5, 520 * p_camera.y() / p_camera.z() + 239.5,
          p_camera.z()};
}

bool InImage(const Eigen::Vector3d& q) {
  return q.z() > 0 && q.x() >= 0 && q.x() <= 639 && q.y() >= 0 && q.y() <= 479;
}

int CountInView(const ViewpointSpec& v, const std::vector<BoxSpec>& list) {
  int n = 0;
  for (const auto& b : list)
    n += InImage(PixelAndDepth(v, {b.center_ne_m.x(), b.center_ne_m.y(), -b.size_m.z()}));
  return n;
}

TEST(Viewpoint, ParkingLotNominalSeesCarsBoxesAndAsphalt) {
  auto w = ReadWorld(kWorldsDir + "/parking_lot.yaml");
  ASSERT_TRUE(w) << w.error().message;
  const ViewpointSpec& v = *FindViewpoint(*w, "nominal");
  EXPECT_DOUBLE_EQ(v.position_ned_m.z(), -12.0);
  EXPECT_NEAR(v.camera_pitch_rad, DegToRad(-60), 1e-12);
  EXPECT_GE(CountInView(v, w->cars), 3);
  EXPECT_GE(CountInView(v, w->boxes), 3);
  // The optical axis meets open asphalt, 12·tan 30° ahead.
  const Eigen::Vector2d axis_ne(v.position_ned_m.x(),
                                v.position_ned_m.y() - 12 * std::tan(DegToRad(30)));
  for (const auto* list : {&w->cars, &w->boxes}) {
    for (const auto& b : *list)
      EXPECT_GT((b.center_ne_m - axis_ne).norm(), 3.0);
  }
  // The open stalls view has the empty stalls (5.75, -5.4) in the middle.
  const ViewpointSpec& stalls = *FindViewpoint(*w, "open_stalls");
  const Eigen::Vector3d q = PixelAndDepth(stalls, {5.75, -5.4, 0});
  EXPECT_LT((q.head<2>() - Eigen::Vector2d(319.5, 239.5)).norm(), 2.0);
}

struct BadViewpoint {
  const char* yaml;
  const char* message;
};

// Printed by the expected message, so test names do not show pointer bytes.
void PrintTo(const BadViewpoint& c, std::ostream* os) {
  *os << c.message;
}

class ViewpointErrors : public ::testing::TestWithParam<BadViewpoint> {};

TEST_P(ViewpointErrors, NameTheField) {
  auto w = ParseWorld(GetParam().yaml, "vp.yaml");
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find(GetParam().message), std::string::npos) << w.error().message;
  EXPECT_EQ(w.error().message.rfind("vp.yaml: ", 0), 0u) << w.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ViewpointErrors,
    ::testing::Values(
        BadViewpoint{"viewpoints: {name: a}\n", "viewpoints: must be a list"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1], fov_deg: 60}\n",
                     "viewpoints[0].fov_deg: unknown field"},
        BadViewpoint{"viewpoints:\n  - {position_ned_m: [0, 0, -1]}\n",
                     "viewpoints[0].name: missing"},
        BadViewpoint{"viewpoints:\n  - {name: [a], position_ned_m: [0, 0, -1]}\n",
                     "viewpoints[0].name: must be a string"},
        BadViewpoint{"viewpoints:\n  - {name: '', position_ned_m: [0, 0, -1]}\n",
                     "viewpoints[0].name: must not be empty"},
        BadViewpoint{"viewpoints:\n  - {name: ok, position_ned_m: [0, 0, -12]}\n  - {name: b}\n",
                     "viewpoints[1].position_ned_m: missing"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, -1]}\n",
                     "viewpoints[0].position_ned_m: must be a list of 3 numbers"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, .nan]}\n",
                     "viewpoints[0].position_ned_m: element 2 must be finite"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, 3]}\n",
                     "viewpoints[0].position_ned_m: D must be < 0 (above the ground), got 3"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, 0]}\n",
                     "viewpoints[0].position_ned_m: D must be < 0 (above the ground), got 0"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1], "
                     "attitude_deg: [90, 0, 0]}\n",
                     "viewpoints[0].attitude_deg: roll must be in (-90, 90), got 90"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1], "
                     "attitude_deg: [0, -95, 0]}\n",
                     "viewpoints[0].attitude_deg: pitch must be in (-90, 90), got -95"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1], "
                     "attitude_deg: [0, 0, north]}\n",
                     "viewpoints[0].attitude_deg: element 2 is not a number"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1], "
                     "camera_pitch_deg: -100}\n",
                     "viewpoints[0].camera_pitch_deg: must be in [-90, 90], got -100"},
        BadViewpoint{"viewpoints:\n  - {name: a, position_ned_m: [0, 0, -1]}\n"
                     "  - {name: a, position_ned_m: [0, 0, -2]}\n",
                     "viewpoints[1].name: duplicate name 'a' (also viewpoints[0])"}));

TEST(Viewpoint, ValidateWorldChecksViewpointsMadeInCode) {
  World w;
  ViewpointSpec v;
  v.name = "v";
  v.position_ned_m = {0, 0, -10};
  w.viewpoints = {v};
  EXPECT_TRUE(ValidateWorld(w));
  w.viewpoints[0].camera_pitch_rad = DegToRad(-90);  // straight down is allowed
  EXPECT_TRUE(ValidateWorld(w));
  w.viewpoints[0].camera_pitch_rad = 1.7;
  Status s = ValidateWorld(w);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("viewpoints[0].camera_pitch_deg"), std::string::npos);
  w.viewpoints[0].camera_pitch_rad = 0;
  w.viewpoints[0].position_ned_m.x() = std::numeric_limits<double>::quiet_NaN();
  s = ValidateWorld(w);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("viewpoints[0].position_ned_m: must be finite"),
            std::string::npos);
}

}  // namespace
}  // namespace palace::sim
