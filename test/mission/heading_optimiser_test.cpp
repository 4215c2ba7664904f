// Step 4's heading (heading_optimiser.hpp): into the wind, the shadow out of view, the plan's
// heading when nothing is known, and the wind read from a hover's tilt.
#include "palace/mission/heading_optimiser.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace palace::mission {
namespace {

double AngleBetween(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * kPi));
}

TEST(HeadingOptimiser, NothingKnownKeepsThePreferredHeading) {
  auto c = OptimiseHeading(HeadingInputs{}, HeadingView{}, 0.1234);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->heading_rad, 0.1234);
  EXPECT_EQ(c->score, 1);
  // Turbulence without a wind direction gives no direction either.
  HeadingInputs in;
  in.turbulence = 1;
  c = OptimiseHeading(in, HeadingView{}, -2.0);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->heading_rad, -2.0);
}

TEST(HeadingOptimiser, AStrongWindTurnsItIntoTheWind) {
  HeadingInputs in;
  in.wind_from_rad = DegToRad(100);
  in.wind_speed_mps = 4.5;
  auto c = OptimiseHeading(in, HeadingView{}, DegToRad(-80));  // the plan: wind behind
  ASSERT_TRUE(c);
  EXPECT_LT(AngleBetween(c->heading_rad, DegToRad(100)), DegToRad(0.6));
  EXPECT_NEAR(c->into_wind, 1, 1e-4);
  EXPECT_NEAR(c->wind_importance, 0.875, 1e-9);  // windy: (4.5 − 1) / 4
  // A light wind (below 1 m/s) and no turbulence: the plan stands.
  in.wind_speed_mps = 0.8;
  c = OptimiseHeading(in, HeadingView{}, DegToRad(-80));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->heading_rad, DegToRad(-80));
  // The rule's weight at 0 switches it off, turbulence's on.
  in.wind_speed_mps = 4.5;
  in.weight_wind = 0;
  in.turbulence = 0.5;
  c = OptimiseHeading(in, HeadingView{}, DegToRad(-80));
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->wind_importance, 0.5, 1e-12);
  EXPECT_LT(AngleBetween(c->heading_rad, DegToRad(100)), DegToRad(0.6));
}

TEST(HeadingOptimiser, TheShadowIsKeptOutOfView) {
  // Sun in the north at 45°: the shadow lies 12 m south of a vehicle 12 m up, 45° from the
  // nadir; heading south, the camera (30° from the nadir) sees it (15° off its axis).
  HeadingInputs in;
  in.sun_azimuth_rad = 0;
  in.sun_elevation_rad = DegToRad(45);
  const HeadingView view;
  auto c = OptimiseHeading(in, view, kPi);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->shadow_out, 1);
  EXPECT_EQ(c->score, 1);
  EXPECT_GT(AngleBetween(c->heading_rad, kPi), DegToRad(20));
  EXPECT_LT(AngleBetween(c->heading_rad, kPi), DegToRad(90));  // the nearest clear heading
  // Heading north the shadow is behind: the plan stands.
  c = OptimiseHeading(in, view, 0.0);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->heading_rad, 0.0);
  // Night (the sun below the horizon): no shadow.
  in.sun_elevation_rad = DegToRad(-5);
  c = OptimiseHeading(in, view, kPi);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->heading_rad, kPi);
}

TEST(HeadingOptimiser, WindAndShadowInConflictMeetHalfway) {
  // The wind from the south wants heading south, where the shadow is (sun north, 45°).
  HeadingInputs in;
  in.sun_azimuth_rad = 0;
  in.sun_elevation_rad = DegToRad(45);
  in.wind_from_rad = kPi;
  in.wind_speed_mps = 5;
  auto c = OptimiseHeading(in, HeadingView{}, 0.0);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->shadow_out, 1);  // the shadow rule wins at equal weights…
  EXPECT_LT(c->score, 1);       // …at the cost of some of the wind's
  EXPECT_GT(c->into_wind, 0.6);
  EXPECT_LT(AngleBetween(c->heading_rad, kPi), DegToRad(90));
  // With the sun's rule weighted down, straight into the wind.
  in.weight_sun = 0;
  c = OptimiseHeading(in, HeadingView{}, 0.0);
  ASSERT_TRUE(c);
  EXPECT_LT(AngleBetween(c->heading_rad, kPi), DegToRad(0.6));
}

TEST(HeadingOptimiser, TheHoverTiltGivesTheWindDirection) {
  // Nose up 3° at yaw 0: the thrust leans south, so the wind comes from the south.
  auto w = WindFromHoverTilt(EulerAngles{0, DegToRad(3), 0});
  ASSERT_TRUE(w);
  EXPECT_LT(AngleBetween(w->from_rad, kPi), 1e-9);
  EXPECT_NEAR(w->tilt_rad, DegToRad(3), 1e-9);
  // Right side down 2° heading east: the thrust leans south.
  w = WindFromHoverTilt(EulerAngles{DegToRad(2), 0, kPi / 2});
  ASSERT_TRUE(w);
  EXPECT_LT(AngleBetween(w->from_rad, kPi), 1e-9);
  EXPECT_FALSE(WindFromHoverTilt(EulerAngles{DegToRad(0.1), 0, 0}));  // level: no direction
  EXPECT_EQ(WindyFromTilt(DegToRad(0.5)), 0);
  EXPECT_NEAR(WindyFromTilt(DegToRad(2.5)), 0.5, 1e-12);
  EXPECT_EQ(WindyFromTilt(DegToRad(6)), 1);
}

TEST(HeadingOptimiser, BadInputsAreNamed) {
  auto expect_bad = [](HeadingInputs in, const char* name) {
    auto c = OptimiseHeading(in, HeadingView{}, 0);
    ASSERT_FALSE(c) << name;
    EXPECT_NE(c.error().message.find(name), std::string::npos) << c.error().message;
  };
  HeadingInputs in;
  in.turbulence = 1.5;
  expect_bad(in, "turbulence");
  in = {};
  in.weight_sun = -1;
  expect_bad(in, "weight_sun");
  in = {};
  in.wind_speed_mps = -3;
  expect_bad(in, "wind_speed_mps");
  in = {};
  in.sun_elevation_rad = 4;
  expect_bad(in, "sun_elevation_rad");
  in = {};
  in.wind_from_rad = INFINITY;
  expect_bad(in, "wind_from_rad");
  EXPECT_FALSE(OptimiseHeading(HeadingInputs{}, HeadingView{}, NAN));
}

}  // namespace
}  // namespace palace::mission
