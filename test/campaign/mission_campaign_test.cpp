// The mission campaign's pure parts: the trial draws, the outcome rules, the records' JSON,
// the summary and the merge of shard folders (tools/campaign/mission_campaign.hpp). The
// campaign flown end to end, sharded on Slurm and merged: slurm_campaign_test.sh.
#include "campaign/mission_campaign.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace palace::campaign {
namespace {

namespace fs = std::filesystem;

MissionTrialRecord Landed(int trial, double error_m) {
  MissionTrialRecord r;
  r.setup.trial = trial;
  r.landed = true;
  r.touchdown_phase = "final";
  r.touchdown_error_m = error_m;
  r.touchdown_speed_mps = 0.4;
  r.estimate_drift_max_m = 0.2;
  r.phase_time_s = {{"final", 5.0}, {"glide", 10.0}};
  r.end_s = 80;
  r.palace_build = "palace test";
  r.outcome = ClassifyMission(r);
  return r;
}

TEST(MissionCampaignDraw, IsAFunctionOfSeedAndTrialAlone) {
  MissionCampaignOptions o;
  o.seed = 11;
  const MissionTrialSetup a = DrawMissionTrial(o, 5), b = DrawMissionTrial(o, 5),
                          c = DrawMissionTrial(o, 6);
  EXPECT_EQ(a.lot.seed, b.lot.seed);
  EXPECT_EQ(a.sim_seed, b.sim_seed);
  EXPECT_EQ(a.start_ne_m, b.start_ne_m);
  EXPECT_NE(a.lot.seed, c.lot.seed);
  o.shard = {2, 4};  // the shard does not change a trial
  EXPECT_EQ(DrawMissionTrial(o, 5).start_ne_m, a.start_ne_m);
}

TEST(MissionCampaignDraw, StartsOutsideTheFieldAndHonoursTheNoSiteShare) {
  MissionCampaignOptions o;
  for (double fraction : {0.0, 1.0}) {
    o.no_site_fraction = fraction;
    for (int t = 0; t < 50; ++t) {
      const MissionTrialSetup s = DrawMissionTrial(o, t);
      const double half = s.lot.field_size_m / 2;
      EXPECT_GT(s.start_ne_m.cwiseAbs().maxCoeff(), half) << "trial " << t;
      EXPECT_LE(s.start_ne_m.cwiseAbs().maxCoeff(), half + 30) << "on the lot's ground";
      EXPECT_LE(s.wind_ne_mps.norm(), o.max_wind_mps);
      if (fraction == 0.0) {
        EXPECT_TRUE(s.safe_site_within_radius);
        EXPECT_GE(s.lot.safe_areas, 1);
      } else {
        EXPECT_FALSE(s.safe_site_within_radius);
        EXPECT_EQ(s.lot.safe_areas, 0);
        // The field reaches past the search radius from the nominal point on every side.
        EXPECT_GE(half - s.landing_ne_m.cwiseAbs().maxCoeff(), o.search_radius_m);
      }
    }
  }
}

TEST(MissionCampaignOutcome, FollowsTheDocumentedOrder) {
  MissionTrialRecord r = Landed(0, 0.2);
  EXPECT_EQ(ClassifyMission(r), MissionOutcome::kLandedSafe);
  r.touchdown_error_m = 3.5;
  EXPECT_EQ(ClassifyMission(r), MissionOutcome::kLost);
  r.touchdown_hazard = true;
  EXPECT_EQ(ClassifyMission(r), MissionOutcome::kLandedHazard);
  r.touchdown_phase = "glide";
  EXPECT_EQ(ClassifyMission(r), MissionOutcome::kCrashed);
  r.failure = "site analysis took over 120 s";
  EXPECT_EQ(ClassifyMission(r), MissionOutcome::kError);

  MissionTrialRecord d = Landed(1, 0.2);
  d.estimate_drift_max_m = 3.2;  // the estimate wandered, though it came down near the site
  EXPECT_EQ(ClassifyMission(d), MissionOutcome::kLost);
  d = Landed(1, 0.2);
  d.touchdown_speed_mps = 2.0;
  EXPECT_EQ(ClassifyMission(d), MissionOutcome::kCrashed);

  MissionTrialRecord a;
  a.aborted = true;
  a.setup.safe_site_within_radius = false;
  EXPECT_EQ(ClassifyMission(a), MissionOutcome::kAbortedCorrect);
  a.setup.safe_site_within_radius = true;
  EXPECT_EQ(ClassifyMission(a), MissionOutcome::kAbortedNeedless);
  MissionTrialRecord t;
  EXPECT_EQ(ClassifyMission(t), MissionOutcome::kTimedOut);
}

TEST(MissionCampaignRecord, RoundTripsThroughJson) {
  MissionTrialRecord r = Landed(3, 0.25);
  r.setup = DrawMissionTrial(MissionCampaignOptions{}, 3);
  r.site_ne_m = Eigen::Vector2d(1.5, -2.0);
  r.last_events = {"final: touchdown"};
  auto back = MissionRecordFromJson(nlohmann::json::parse(ToJson(r).dump()));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(ToJson(*back), ToJson(r));
  EXPECT_FALSE(MissionRecordFromJson(nlohmann::json{{"kind", "slad"}}));
  auto bad = MissionRecordFromJson(nlohmann::json{{"kind", "mission"}, {"trial", 1}});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("malformed"), std::string::npos);
}

TEST(MissionCampaignSummary, CountsRatesAndTheTouchdownDistribution) {
  std::vector<MissionTrialRecord> records = {Landed(0, 0.1), Landed(1, 0.3), Landed(2, 0.2)};
  MissionTrialRecord abort;
  abort.setup.trial = 3;
  abort.setup.safe_site_within_radius = false;
  abort.aborted = true;
  abort.outcome = ClassifyMission(abort);
  records.push_back(abort);
  const nlohmann::json s = SummariseMissions(records, CampaignJson(MissionCampaignOptions{}));
  EXPECT_EQ(s["trials"], 4);
  EXPECT_EQ(s["landed_safe"], 3);
  EXPECT_EQ(s["aborted_correct"], 1);
  for (const char* key : {"landed_hazard", "aborted_needless", "lost", "crashed", "timed_out"})
    EXPECT_EQ(s[key], 0) << key;
  EXPECT_DOUBLE_EQ(s["with_safe_site"]["safe_landing_rate"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["without_safe_site"]["correct_abort_rate"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["touchdown_error_m"]["median"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["touchdown_error_m"]["max"].get<double>(), 0.3);
  EXPECT_EQ(s["phase_time_s"]["glide"]["trials"], 3);
  EXPECT_NE(FormatMissionTable(s).find("3/3"), std::string::npos);
}

class MissionCampaignMerge : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() / ("palace_mission_merge_" + std::to_string(::getpid()));
    fs::remove_all(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string Shard(const std::string& name, const MissionCampaignOptions& o,
                    const std::vector<MissionTrialRecord>& records) {
    const fs::path d = m_dir / name;
    fs::create_directories(d);
    EXPECT_TRUE(WriteMissionOutputs(d, records, CampaignJson(o)));
    std::ofstream(d / "campaign.json") << CampaignJson(o).dump();
    return d.string();
  }
  fs::path m_dir;
};

TEST_F(MissionCampaignMerge, JoinsShardsAndRefusesWhatIsNotOneCampaign) {
  MissionCampaignOptions o;
  o.trials = 3;
  o.shard = {1, 2};
  const std::string a = Shard("a", o, {Landed(0, 0.1), Landed(2, 0.3)});
  o.shard = {2, 2};
  const std::string b = Shard("b", o, {Landed(1, 0.2)});
  EXPECT_TRUE(IsMissionCampaignDir(a));
  auto merged = MergeMissionDirs({a, b});
  ASSERT_TRUE(merged) << merged.error().message;
  ASSERT_EQ(merged->records.size(), 3u);
  EXPECT_EQ(merged->records[1].setup.trial, 1);
  EXPECT_TRUE(merged->warnings.empty());
  EXPECT_EQ(merged->campaign["shard"], "");

  auto twice = MergeMissionDirs({a, a});
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("found twice"), std::string::npos);
  o.seed = 2;
  const std::string other = Shard("other", o, {Landed(1, 0.2)});
  auto mixed = MergeMissionDirs({a, other});
  ASSERT_FALSE(mixed);
  EXPECT_NE(mixed.error().message.find("a different campaign"), std::string::npos);
  auto partial = MergeMissionDirs({a});
  ASSERT_TRUE(partial);
  ASSERT_EQ(partial->warnings.size(), 1u);
  EXPECT_NE(partial->warnings[0].find("1 of 3"), std::string::npos);

  std::ofstream(fs::path(b) / "trials.jsonl", std::ios::app) << "{not json\n";
  auto broken = MergeMissionDirs({a, b});
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().message.find("trials.jsonl:2"), std::string::npos);
}

}  // namespace
}  // namespace palace::campaign
