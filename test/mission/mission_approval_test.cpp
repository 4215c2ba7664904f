// The autonomy levels' key decisions (§3.2, docs/mission.md "Autonomy levels"), flown in the
// simulator: at approve_all the mission waits for the operator at step 1 (the nominal landing
// point in view), at the chosen site and at step 7's switch to vision; a rejected site is
// searched past; the approval timeout takes each decision when no one answers; with no timeout
// the mission waits.
#include <gtest/gtest.h>

#include "bundled_mission.hpp"

namespace palace::sim_mission {
namespace {

class MissionApproval : public test::BundledMissionTest {
 protected:
  static mission::MissionPlan ApproveAll(double timeout_s) {
    mission::MissionPlan plan = *s_plan;
    plan.autonomy = mission::AutonomyLevel::kApproveAll;
    plan.approval_timeout_s = timeout_s;
    return plan;
  }
  static int Count(const MissionRunResult& r, const std::string& text) {
    int n = 0;
    for (const auto& [t, line] : r.events)
      n += line.find(text) != std::string::npos ? 1 : 0;
    return n;
  }
};

TEST_F(MissionApproval, AtApproveAllTheThreeDecisionsWaitForTheOperatorsAnswers) {
  MissionRunOptions o;
  o.simulation.seed = 1;
  o.timeout_s = 500;
  o.review_answer_delay_s = 3;  // approves each after 3 s
  auto run = RunSimulatedMission(*s_world, ApproveAll(0), o);
  ASSERT_TRUE(run) << run.error().message;
  const MissionRunResult& r = *run;
  EXPECT_EQ(Count(r, "in view awaits approval (no timeout)"), 1) << Timeline(r);
  EXPECT_EQ(Count(r, "landing area approved by the operator"), 1) << Timeline(r);
  EXPECT_EQ(Count(r, "site approved by the operator"), 1) << Timeline(r);
  EXPECT_EQ(Count(r, "switch to vision navigation approved by the operator"), 1) << Timeline(r);
  ASSERT_TRUE(r.landed) << Timeline(r);
  EXPECT_FALSE(r.touchdown_hazard) << Timeline(r);
  EXPECT_LT(r.touchdown_error_m, 0.5) << Timeline(r);
  // The reviews in the phase timeline: three, each followed by what was approved (the switch
  // is approved over the viewpoint: the first glide step follows in the same cycle).
  std::vector<std::string> after;
  for (std::size_t i = 0; i + 1 < r.phases.size(); ++i)
    if (r.phases[i].second == "review") after.push_back(r.phases[i + 1].second);
  EXPECT_EQ(after, (std::vector<std::string>{"survey_settle", "centre", "glide"})) << Timeline(r);
}

TEST_F(MissionApproval, ARejectedSiteIsSearchedPastAndARejectedAreaAborts) {
  MissionRunOptions o;
  o.simulation.seed = 1;
  o.timeout_s = 600;
  o.review_answer_delay_s = 1;
  o.review_answers = {mission::Command::kApprove, mission::Command::kReject};
  auto run = RunSimulatedMission(*s_world, ApproveAll(0), o);
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_EQ(Count(*run, "site rejected by the operator"), 1) << Timeline(*run);
  EXPECT_GE(Count(*run, "site approved by the operator"), 1) << Timeline(*run);
  ASSERT_TRUE(run->landed) << Timeline(*run);
  EXPECT_FALSE(run->touchdown_hazard) << Timeline(*run);

  o.review_answers = {mission::Command::kReject};  // the landing area itself
  run = RunSimulatedMission(*s_world, ApproveAll(0), o);
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_TRUE(HasEvent(*run, "abort: the operator rejected the landing area")) << Timeline(*run);
  EXPECT_FALSE(run->landed);
}

TEST_F(MissionApproval, TheTimeoutTakesEachDecisionAndWithoutOneTheMissionWaits) {
  MissionRunOptions o;
  o.simulation.seed = 1;
  o.timeout_s = 500;
  auto run = RunSimulatedMission(*s_world, ApproveAll(5), o);
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_EQ(Count(*run, "taken: no answer from the operator"), 3) << Timeline(*run);
  ASSERT_TRUE(run->landed) << Timeline(*run);
  EXPECT_FALSE(run->touchdown_hazard);

  o.timeout_s = 80;  // no answer, no timeout: still waiting over the nominal point (from 43 s)
  run = RunSimulatedMission(*s_world, ApproveAll(0), o);
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_TRUE(run->timed_out);
  ASSERT_FALSE(run->phases.empty());
  EXPECT_EQ(run->phases.back().second, "review") << Timeline(*run);
  EXPECT_FALSE(run->site_true_inertial_m);
}

}  // namespace
}  // namespace palace::sim_mission
