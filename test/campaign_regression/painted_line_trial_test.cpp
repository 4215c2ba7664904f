// A campaign mission that used to touch down on a hazard, flown again (label regression: a
// whole mission, ~20 s). Trial 72 of the 200-mission campaign (seed 1, 640×480) chose a site
// beside a north–south stall line; its feature sat on the line's edge, NCC slid along the line
// in the last glide steps and the constant-estimate descent carried the slide on: 9 m north of
// the site, on a car. With the feature chosen off the line (TrackerOptions::min_isotropy) and
// edge matches held to the prediction along the edge (edge_eigen_ratio) it lands on the site.
#include <gtest/gtest.h>

#include "campaign/mission_campaign.hpp"

namespace palace::campaign {
namespace {

TEST(PaintedLineTrial, TheFeatureDoesNotSlideAlongTheStallLine) {
  MissionCampaignOptions o;
  o.trials = 200;
  o.seed = 1;
  auto record = RunMissionTrial(o, 72);
  ASSERT_TRUE(record) << record.error().message;
  EXPECT_EQ(record->outcome, MissionOutcome::kLandedSafe) << MissionOutcomeName(record->outcome);
  EXPECT_LT(record->touchdown_error_m, 1.0);
  ASSERT_TRUE(record->touchdown_nav_error_ne_m);
  // The navigation's error at touchdown: what the slide had made 9 m, north.
  EXPECT_LT(record->touchdown_nav_error_ne_m->norm(), 0.5);
}

}  // namespace
}  // namespace palace::campaign
