#include "palace/eval/trial_verdict.hpp"

#include <gtest/gtest.h>

#include "eval_scene.hpp"

namespace palace::eval {
namespace {

// The 1 × 1 × 0.5 m box at the origin on a 14 m grid: unsafe within 0.5 + 1.5 m of its
// centre along an axis (a 3 m lander touches it), safe beyond.
sim::LandingTruth BoxTruth() {
  auto truth =
      sim::ComputeLandingTruth(test::BoxWorld(), sim::LanderSpec{}, test::GridAroundBox(14.0));
  EXPECT_TRUE(truth) << truth.error().message;
  return std::move(*truth);
}

TEST(JudgeTrial, ASiteOnTheObstacleIsAFalsePositive) {
  auto v = JudgeTrial(BoxTruth(), Eigen::Vector2d(0.1, -0.2), false);
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->outcome, Outcome::kFalsePositive);
  ASSERT_TRUE(v->site_clearance_m);
  EXPECT_DOUBLE_EQ(*v->site_clearance_m, 0.0);  // an unsafe cell is its own hazard
}

TEST(JudgeTrial, ASiteWithinHalfABaseOfTheObstacleIsAFalsePositive) {
  // 1.0 m from the box's side: the lander's 1.5 m radius reaches over it.
  const sim::LandingTruth truth = BoxTruth();
  auto v = JudgeTrial(truth, Eigen::Vector2d(1.5, 0.0), false);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->outcome, Outcome::kFalsePositive);
  // 0.2 m beyond the lander's reach: safe, with 0.2 m of room (to within a 5 cm cell).
  auto w = JudgeTrial(truth, Eigen::Vector2d(0.0, -2.2), true);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->outcome, Outcome::kSuccess);
  ASSERT_TRUE(w->site_clearance_m);
  EXPECT_NEAR(*w->site_clearance_m, 0.2, 0.08);
}

TEST(JudgeTrial, ASiteClearOfTheObstacleIsASuccessWithItsClearance) {
  auto v = JudgeTrial(BoxTruth(), Eigen::Vector2d(4.0, 0.0), false);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->outcome, Outcome::kSuccess);
  ASSERT_TRUE(v->site_clearance_m);
  EXPECT_NEAR(*v->site_clearance_m, 4.0 - 0.5 - 1.5, 0.08);
}

TEST(JudgeTrial, ASiteOffTheGridIsAFalsePositiveWithoutClearance) {
  auto v = JudgeTrial(BoxTruth(), Eigen::Vector2d(7.5, 0.0), false);  // the grid ends at 7 m
  ASSERT_TRUE(v);
  EXPECT_EQ(v->outcome, Outcome::kFalsePositive);
  EXPECT_FALSE(v->site_clearance_m);
  auto nan = JudgeTrial(BoxTruth(), Eigen::Vector2d(NAN, 0.0), false);
  ASSERT_TRUE(nan);
  EXPECT_EQ(nan->outcome, Outcome::kFalsePositive);
}

TEST(JudgeTrial, OnBareGroundASiteIsASuccessWithNoHazardInSight) {
  auto truth = sim::ComputeLandingTruth(sim::World{}, sim::LanderSpec{}, test::GridAroundBox(8.0));
  ASSERT_TRUE(truth);
  auto v = JudgeTrial(*truth, Eigen::Vector2d(1.0, 1.0), false);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->outcome, Outcome::kSuccess);
  EXPECT_FALSE(v->site_clearance_m);  // +inf: no hazard on the grid
}

TEST(JudgeTrial, NoSiteIsAFalseNegativeOnlyWhenASafeSiteWasInFullView) {
  const sim::LandingTruth truth = BoxTruth();
  auto missed = JudgeTrial(truth, std::nullopt, true);
  ASSERT_TRUE(missed);
  EXPECT_EQ(missed->outcome, Outcome::kFalseNegative);
  EXPECT_FALSE(missed->site_clearance_m);
  auto right = JudgeTrial(truth, std::nullopt, false);
  ASSERT_TRUE(right);
  EXPECT_EQ(right->outcome, Outcome::kSuccess);
}

TEST(JudgeTrial, ATruthWhoseMapsAreNotItsGridsIsRefused) {
  auto v = JudgeTrial(sim::LandingTruth{}, Eigen::Vector2d(0.0, 0.0), false);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code, ErrorCode::kInvalidArgument);
  sim::LandingTruth truth = BoxTruth();
  truth.distance_to_hazard_m = cv::Mat();
  EXPECT_FALSE(JudgeTrial(truth, std::nullopt, false));
}

}  // namespace
}  // namespace palace::eval
