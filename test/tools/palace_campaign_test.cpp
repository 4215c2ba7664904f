// palace_campaign end to end: a tiny SLAD campaign, its shards merged back, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/tool_run.hpp"

namespace {

using nlohmann::json;
using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
using palace::test::fs::exists;

const std::vector<std::string> kSafeAreaConditions = {"safe_areas=0", "safe_areas=1",
                                                      "safe_areas=2", "safe_areas=3"};

std::vector<json> ReadLines(const std::string& path) {
  std::vector<json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

class CampaignTool : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    ASSERT_TRUE(exists(std::string(PALACE_TOOLS_DIR) + "/palace_campaign"))
        << "build the palace_campaign target first";
  }
  ToolRun Slad(const std::string& args, const std::string& out) {
    return Tool("palace_campaign slad --trials 1 --experiments safe_areas " + args + " -o " +
                Path(out));
  }
  // A stereo setting that changes a trial's result (`option` on the command line, `key` in the
  // records and the summary): recorded in every trial and the summary, and a campaign of the
  // default setting is not merged with it (merge names what differs).
  void ExpectRecordedAndNotMixed(const std::string& option, const std::string& key,
                                 const json& value, const json& fallback,
                                 const std::string& refusal) {
    ASSERT_EQ(Slad("--only safe_areas=0#0 " + option, "set").exit_code, 0);
    const std::vector<json> trials = ReadLines(Path("set/trials.jsonl"));
    ASSERT_EQ(trials.size(), 1u);
    EXPECT_EQ(trials[0].at(key), value);
    EXPECT_NE(trials[0].at("outcome"), "error") << trials[0].dump();
    EXPECT_EQ(ReadJson(Path("set/summary.json")).at("campaign").at(key), value);
    ASSERT_EQ(Slad("--only safe_areas=1#0", "default").exit_code, 0);
    EXPECT_EQ(ReadLines(Path("default/trials.jsonl")).at(0).at(key), fallback);
    const ToolRun mixed =
        Tool("palace_campaign merge " + Path("set") + " " + Path("default") + " -o " + Path("m"));
    EXPECT_EQ(mixed.exit_code, 1);
    EXPECT_NE(mixed.output.find(refusal), std::string::npos) << mixed.output;
  }
};

// The counts of every condition of a summary.
std::string Counts(const json& summary) {
  std::ostringstream s;
  for (const auto& [id, c] : summary.at("conditions").items())
    s << id << ":" << c.at("trials") << "," << c.at("success") << "," << c.at("false_positive")
      << "," << c.at("false_negative") << "," << c.at("error") << ";";
  return s.str();
}

TEST_F(CampaignTool, TinyCampaignAndItsShardsAgree) {
  const ToolRun run = Slad("", "all");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("trial 4/4"), std::string::npos) << run.output;  // progress
  EXPECT_NE(run.output.find("Fig 4.16"), std::string::npos) << run.output;   // the table

  const std::vector<json> trials = ReadLines(Path("all/trials.jsonl"));
  ASSERT_EQ(trials.size(), 4u);
  std::set<std::string> outcomes = {"success", "false_positive", "false_negative", "error"};
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const json& t = trials[i];
    EXPECT_EQ(t.at("condition"), kSafeAreaConditions[i]);
    EXPECT_EQ(t.at("experiment"), "safe_areas");
    EXPECT_EQ(t.at("trial"), 0);
    EXPECT_TRUE(outcomes.count(t.at("outcome").get<std::string>())) << t.dump();
    for (const char* key : {"value", "seed", "found", "pixel", "world_ne", "confidence", "reason",
                            "roughness_limit_m", "slad_ms", "stereo_ms", "truth_safe_visible"})
      EXPECT_TRUE(t.contains(key)) << key;
    if (t.at("outcome") == "error") continue;
    EXPECT_EQ(t.at("found").get<bool>(), t.at("world_ne").is_array()) << t.dump();
    if (!t.at("found").get<bool>()) {
      EXPECT_EQ(t.at("outcome") == "false_negative", t.at("truth_safe_visible").get<bool>());
    }
    EXPECT_GT(t.at("stereo_ms").get<double>(), 0.0);
  }
  // Different conditions, different scenes.
  EXPECT_NE(trials[0].at("seed"), trials[1].at("seed"));

  const json summary = ReadJson(Path("all/summary.json"));
  for (const std::string& id : kSafeAreaConditions) {
    ASSERT_TRUE(summary.at("conditions").contains(id)) << id;
    const json& c = summary.at("conditions").at(id);
    EXPECT_EQ(c.at("trials"), 1);
    EXPECT_EQ(c.at("success").get<int>() + c.at("false_positive").get<int>() +
                  c.at("false_negative").get<int>() + c.at("error").get<int>(),
              1);
  }
  EXPECT_EQ(summary.at("experiments").at(0).at("conditions"), json(kSafeAreaConditions));
  EXPECT_TRUE(exists(Path("all/slad_safe_areas.png")));

  // Shards 1/2 and 2/2 split the trials; merged, they are the unsharded campaign.
  ASSERT_EQ(Slad("--shard 1/2", "s1").exit_code, 0);
  ASSERT_EQ(Slad("--shard 2/2", "s2").exit_code, 0);
  EXPECT_EQ(ReadLines(Path("s1/trials.jsonl")).size(), 2u);
  EXPECT_EQ(ReadLines(Path("s2/trials.jsonl")).size(), 2u);
  const ToolRun merge =
      Tool("palace_campaign merge " + Path("s2") + " " + Path("s1") + " -o " + Path("merged"));
  ASSERT_EQ(merge.exit_code, 0) << merge.output;
  const json merged = ReadJson(Path("merged/summary.json"));
  EXPECT_EQ(Counts(merged), Counts(summary));
  const std::vector<json> merged_trials = ReadLines(Path("merged/trials.jsonl"));
  ASSERT_EQ(merged_trials.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(merged_trials[i].at("condition"), trials[i].at("condition"));  // campaign order
    EXPECT_EQ(merged_trials[i].at("outcome"), trials[i].at("outcome"));
    EXPECT_EQ(merged_trials[i].at("seed"), trials[i].at("seed"));
  }
  EXPECT_TRUE(exists(Path("merged/slad_safe_areas.png")));

  // The same trial twice, and shards of another campaign, are refused.
  const ToolRun twice =
      Tool("palace_campaign merge " + Path("s1") + " " + Path("s1") + " -o " + Path("m2"));
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.output.find("is also in"), std::string::npos) << twice.output;
  std::ifstream first(Path("s2/trials.jsonl"));
  std::string line;
  std::getline(first, line);
  json other = json::parse(line);
  other["campaign_seed"] = 7;
  other["trial"] = 0;
  palace::test::fs::create_directories(Path("other"));
  Write("other/trials.jsonl", other.dump() + "\n");
  const ToolRun mixed =
      Tool("palace_campaign merge " + Path("s1") + " " + Path("other") + " -o " + Path("m3"));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.output.find("campaign seed 7"), std::string::npos) << mixed.output;
}

// --save-failures leaves pictures for exactly the trials SLAD got wrong; --only reruns
// one trial alone, the same trial (seed and outcome), and --save-trials pictures it whatever
// its outcome.
TEST_F(CampaignTool, PicturesOfFailuresAndOneTrialAgain) {
  ASSERT_EQ(Slad("--save-failures", "f").exit_code, 0);
  const std::vector<json> trials = ReadLines(Path("f/trials.jsonl"));
  ASSERT_EQ(trials.size(), 4u);
  for (const json& t : trials) {
    const std::string dir = Path("f/pictures/" + t.at("condition").get<std::string>() + "_0");
    // A false positive or negative has pictures; a success has none, nor has an error (the
    // trial did not run to the end).
    const bool failed = t.at("outcome") == "false_positive" || t.at("outcome") == "false_negative";
    EXPECT_EQ(exists(dir), failed) << t.dump();
    if (!failed) continue;
    for (const char* name : {"left_site.png", "slad_maps.png", "truth.png", "trial.json"})
      EXPECT_TRUE(exists(dir + "/" + name)) << dir << "/" << name;
  }

  const ToolRun one = Slad("--only safe_areas=2#0 --save-trials", "one");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const std::vector<json> again = ReadLines(Path("one/trials.jsonl"));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].at("condition"), "safe_areas=2");
  EXPECT_EQ(again[0].at("seed"), trials[2].at("seed"));
  EXPECT_EQ(again[0].at("outcome"), trials[2].at("outcome"));
  EXPECT_TRUE(exists(Path("one/pictures/safe_areas=2_0/truth.png")));
  const json record = ReadJson(Path("one/pictures/safe_areas=2_0/trial.json"));
  EXPECT_EQ(record.at("seed"), again[0].at("seed"));

  const auto expect_refused = [this](const std::string& only, const std::string& named) {
    const ToolRun r = Slad("--only " + only, "bad");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  };
  expect_refused("height=10#0", "no condition 'height=10'");  // not among --experiments
  expect_refused("safe_areas=1#1", "from 0 to 0");            // --trials 1
  expect_refused("safe_areas=1", "<condition>#<trial>");
  expect_refused("safe_areas=1#x", "whole number");
}

// --frames N averages N hover frames per trial.
TEST_F(CampaignTool, HoverFramesAreRecordedAndNotMixed) {
  ExpectRecordedAndNotMixed("--frames 2", "frames", 2, 1, "frames 1 differs from 2");
}

// --paths 3 runs the stereo without the diagonal paths.
TEST_F(CampaignTool, StereoPathsAreRecordedAndNotMixed) {
  ExpectRecordedAndNotMixed("--paths 3", "paths", 3, 5, "semi-global paths 5 differs from 3");
}

// --calibrated-noise keeps SLAD's noise model at its calibrated 0.1 px; by default it follows the
// stereo's estimate of each frame's disparity error where larger. Records carry the estimate
// either way and the σ_d in force.
TEST_F(CampaignTool, NoiseModelIsRecordedAndNotMixed) {
  ExpectRecordedAndNotMixed("--calibrated-noise", "noise_model", "calibrated", "measured",
                            "noise model 'measured' differs from 'calibrated'");
  const json calibrated = ReadLines(Path("set/trials.jsonl")).at(0);
  const json measured = ReadLines(Path("default/trials.jsonl")).at(0);
  EXPECT_DOUBLE_EQ(calibrated.at("disparity_sigma_px").get<double>(), 0.1);
  EXPECT_TRUE(calibrated.at("measured_disparity_sigma_px").is_number()) << calibrated.dump();
  const double estimate = measured.at("measured_disparity_sigma_px").get<double>();
  EXPECT_GT(estimate, 0.03);
  EXPECT_LT(estimate, 0.3);
  EXPECT_DOUBLE_EQ(measured.at("disparity_sigma_px").get<double>(), std::max(0.1, estimate));
}

// The cameras' auto-exposure settles at each trial's pose by default (the gain recorded);
// --fixed-exposure keeps the nominal exposure, and the two are not merged.
TEST_F(CampaignTool, ExposureIsRecordedAndNotMixed) {
  ExpectRecordedAndNotMixed("--fixed-exposure", "exposure", "fixed", "auto",
                            "exposure 'auto' differs from 'fixed'");
  EXPECT_DOUBLE_EQ(ReadLines(Path("set/trials.jsonl")).at(0).at("exposure_gain").get<double>(), 1);
  const double settled =
      ReadLines(Path("default/trials.jsonl")).at(0).at("exposure_gain").get<double>();
  EXPECT_GE(settled, 0.25);  // within the shutter limits, and moved from nominal
  EXPECT_LE(settled, 8.0);
  EXPECT_NE(settled, 1.0);
}

// --texture puts a photograph on every lot's ground (here the shared aerial frame, read in
// place): recorded by file name, not merged with procedural lots. Every record carries the
// truth's margin from SLAD's decision boundary and SLAD's "descend", and the summary splits
// success into the trials the rig can resolve and the rest.
TEST_F(CampaignTool, SharedDataPhotographicGroundIsRecordedAndNotMixed) {
  const std::string aero =
      std::string(PALACE_SHARED_DATA_DIR) + "/track/opencv_aero_pair/aero1.jpg";
  ExpectRecordedAndNotMixed("--texture " + aero, "ground_texture", "aero1.jpg", "",
                            "ground texture '' differs from 'aero1.jpg'");
  for (const char* dir : {"set", "default"}) {
    const json trial = ReadLines(Path(std::string(dir) + "/trials.jsonl")).at(0);
    ASSERT_TRUE(trial.at("descend").is_boolean()) << trial.dump();
    // 12 m up; safe_areas=0 has no safe site, safe_areas=1 a 6 m area: both clear answers.
    ASSERT_TRUE(trial.at("truth_margin_m").is_number()) << trial.dump();
    const json summary = ReadJson(Path(std::string(dir) + "/summary.json"));
    const json& totals = summary.at("totals");
    EXPECT_EQ(totals.at("resolvable").at("trials").get<int>() +
                  totals.at("unresolvable").at("trials").get<int>(),
              1);
    EXPECT_EQ(totals.at("resolvable").at("trials").get<int>(),
              trial.at("truth_margin_m").get<double>() >= 0.3 ? 1 : 0)
        << trial.dump();
  }
  const ToolRun missing = Slad("--texture " + Path("none.png"), "x");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("none.png: no such image file"), std::string::npos)
      << missing.output;
}

// Every record names the sources the campaign was built from; shards of different builds are
// merged with a warning that names both, and the summary lists every build.
TEST_F(CampaignTool, BuildsAreRecordedAndMixedOnesNamed) {
  ASSERT_EQ(Slad("--only safe_areas=0#0", "a").exit_code, 0);
  ASSERT_EQ(Slad("--only safe_areas=1#0", "b").exit_code, 0);
  const std::vector<json> trials = ReadLines(Path("a/trials.jsonl"));
  ASSERT_EQ(trials.size(), 1u);
  const std::string build = trials[0].at("palace_build");
  EXPECT_EQ(build.rfind("palace ", 0), 0u) << build;
  EXPECT_EQ(ReadJson(Path("a/summary.json")).at("campaign").at("palace_builds"), json({build}));
  json other = ReadLines(Path("b/trials.jsonl")).at(0);
  other["palace_build"] = "palace 0.0.1+elsewhere";
  Write("b/trials.jsonl", other.dump() + "\n");
  const ToolRun merged =
      Tool("palace_campaign merge " + Path("a") + " " + Path("b") + " -o " + Path("m"));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_NE(merged.output.find("built from palace 0.0.1+elsewhere"), std::string::npos)
      << merged.output;
  EXPECT_NE(merged.output.find(build), std::string::npos) << merged.output;
  EXPECT_EQ(ReadJson(Path("m/summary.json")).at("campaign").at("palace_builds"),
            json({build, "palace 0.0.1+elsewhere"}));
}

TEST_F(CampaignTool, BadCommandLinesAreNamed) {
  const ToolRun help = Tool("palace_campaign --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--shard i/N"), std::string::npos);
  EXPECT_EQ(Tool("palace_campaign").exit_code, 2);
  const auto expect_usage_error = [](const ToolRun& r, const std::string& named) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  };
  expect_usage_error(Tool("palace_campaign frobnicate"), "frobnicate");
  expect_usage_error(
      Tool("palace_campaign slad --trials 1 --experiments safe_areas,wind -o " + Path("x")),
      "wind");
  expect_usage_error(Tool("palace_campaign slad --trials 0 -o " + Path("x")), "--trials");
  expect_usage_error(Tool("palace_campaign slad --trials 1.5 -o " + Path("x")), "--trials");
  expect_usage_error(Tool("palace_campaign slad --trials 1 --frames 0 -o " + Path("x")),
                     "--frames");
  for (const char* paths : {"4", "7", "2"})
    expect_usage_error(
        Tool("palace_campaign slad --trials 1 --paths " + std::string(paths) + " -o " + Path("x")),
        "--paths");
  expect_usage_error(Tool("palace_campaign slad -o " + Path("x")), "--trials");
  expect_usage_error(Tool("palace_campaign slad --trials 1"), "-o DIR");
  for (const char* shard : {"3/2", "0/2", "1", "a/b", "1/0", "1/2/3"})
    expect_usage_error(
        Tool("palace_campaign slad --trials 1 --shard " + std::string(shard) + " -o " + Path("x")),
        "--shard");
  expect_usage_error(Tool("palace_campaign slad --trials 1 --bogus -o " + Path("x")), "--bogus");
  expect_usage_error(Tool("palace_campaign merge -o " + Path("x")), "shard folders");
  expect_usage_error(Tool("palace_campaign merge " + Path("none")), "-o DIR");
  const ToolRun missing = Tool("palace_campaign merge " + Path("none") + " -o " + Path("x"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find(Path("none") + ": no trials.jsonl"), std::string::npos)
      << missing.output;
  palace::test::fs::create_directories(Path("bad"));
  Write("bad/trials.jsonl", "{\"condition\": \"safe_areas=0\"}\n");
  const ToolRun malformed = Tool("palace_campaign merge " + Path("bad") + " -o " + Path("x"));
  EXPECT_EQ(malformed.exit_code, 1);
  EXPECT_NE(malformed.output.find("trials.jsonl:1"), std::string::npos) << malformed.output;
}

}  // namespace
