#include "campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "campaign_plot.hpp"
#include "cli.hpp"
#include "experiments.hpp"

namespace palace::campaign {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Stats {
  double sum = 0, min = std::numeric_limits<double>::infinity(), max = -min;
  int n = 0;
  void Add(double v) {
    sum += v;
    min = std::min(min, v);
    max = std::max(max, v);
    ++n;
  }
  json ToJson() const {
    if (n == 0) return {{"mean", nullptr}, {"min", nullptr}, {"max", nullptr}};
    return {{"mean", sum / n}, {"min", min}, {"max", max}};
  }
};

struct Counts {
  int trials = 0, found = 0, visible = 0;
  int outcome[4] = {0, 0, 0, 0};
  int resolvable = 0, resolvable_success = 0;
  int unresolvable = 0, unresolvable_success = 0, unresolvable_descend = 0;
  Stats slad, stereo;
};

json Rate(int count, int trials) {
  return trials > 0 ? json(static_cast<double>(count) / trials) : json(nullptr);
}

json CountsJson(const Counts& c) {
  const int s = c.outcome[static_cast<int>(Outcome::kSuccess)];
  const int fp = c.outcome[static_cast<int>(Outcome::kFalsePositive)];
  const int fn = c.outcome[static_cast<int>(Outcome::kFalseNegative)];
  const int err = c.outcome[static_cast<int>(Outcome::kError)];
  return {{"trials", c.trials},
          {"success", s},
          {"false_positive", fp},
          {"false_negative", fn},
          {"error", err},
          {"success_rate", Rate(s, c.trials)},
          {"false_positive_rate", Rate(fp, c.trials)},
          {"false_negative_rate", Rate(fn, c.trials)},
          {"error_rate", Rate(err, c.trials)},
          {"found", c.found},
          {"truth_safe_visible", c.visible},
          {"slad_ms", c.slad.ToJson()},
          {"stereo_ms", c.stereo.ToJson()},
          {"resolvable",
           {{"trials", c.resolvable},
            {"success", c.resolvable_success},
            {"success_rate", Rate(c.resolvable_success, c.resolvable)}}},
          {"unresolvable",
           {{"trials", c.unresolvable},
            {"success", c.unresolvable_success},
            {"descend", c.unresolvable_descend}}}};
}

void Add(const TrialRecord& r, Counts* c) {
  ++c->trials;
  ++c->outcome[static_cast<int>(r.outcome)];
  if (r.outcome == Outcome::kError) return;
  c->found += r.found ? 1 : 0;
  c->visible += r.truth_safe_visible ? 1 : 0;
  const bool success = r.outcome == Outcome::kSuccess;
  if (Resolvable(r)) {
    ++c->resolvable;
    c->resolvable_success += success ? 1 : 0;
  } else {
    ++c->unresolvable;
    c->unresolvable_success += success ? 1 : 0;
    c->unresolvable_descend += r.descend ? 1 : 0;
  }
  c->slad.Add(r.slad_ms);
  c->stereo.Add(r.stereo_ms);
}

std::string Percent(const json& rate) {
  if (!rate.is_number()) return "-";
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", 100.0 * rate.get<double>());
  return text;
}

}  // namespace

bool Resolvable(const TrialRecord& r) {
  constexpr double kMinMarginM = 0.3, kMaxHeightM = 20.0;
  return r.truth_margin_m && *r.truth_margin_m >= kMinMarginM &&
         MakeCondition(r.experiment, r.value).height_m <= kMaxHeightM;
}

json Summarise(const std::vector<TrialRecord>& records, const CampaignInfo& info) {
  std::map<std::string, Counts> per_condition;
  Counts totals;
  for (const TrialRecord& r : records) {
    Add(r, &per_condition[r.condition]);
    Add(r, &totals);
  }
  json experiments = json::array();
  json conditions = json::object();
  for (const std::string& name : info.experiments) {
    const Experiment* e = FindExperiment(name);
    if (e == nullptr) continue;
    json ids = json::array();
    for (double v : e->values) {
      const Condition c = MakeCondition(name, v);
      ids.push_back(c.id);
      json j = CountsJson(per_condition[c.id]);
      j["experiment"] = name;
      j["value"] = v;
      j["thesis"] = ThesisReference(c);
      conditions[c.id] = std::move(j);
    }
    experiments.push_back({{"name", e->name},
                           {"figure", e->figure},
                           {"axis", e->axis},
                           {"values", e->values},
                           {"conditions", std::move(ids)}});
  }
  json campaign = {{"seed", info.seed},
                   {"trials_per_condition", info.trials_per_condition},
                   {"pyramid_level", info.pyramid_level},
                   {"frames", info.frames},
                   {"paths", info.paths},
                   {"noise_model", info.noise_model},
                   {"ground_texture", info.ground_texture},
                   {"exposure", info.exposure},
                   {"palace_builds", info.palace_builds},
                   {"shard", info.shard.empty() ? json(nullptr) : json(info.shard)},
                   {"experiments", info.experiments}};
  if (!info.sources.empty()) campaign["merged_from"] = info.sources;
  json summary = {{"campaign", std::move(campaign)},
                  {"totals", CountsJson(totals)},
                  {"experiments", std::move(experiments)},
                  {"conditions", conditions}};
  // Each condition also at the top level (summary["height=20"]), so that a script reads a
  // condition's trials / success / false_positive / false_negative by its id alone (condition
  // ids never collide with the keys above).
  for (auto& [id, counts] : conditions.items())
    summary[id] = counts;
  return summary;
}

namespace {

// "success/trials" of the resolvable trials, and the unresolvable ones' "descend" answers.
std::string ResolvableText(const json& c) {
  const json& r = c.at("resolvable");
  return std::to_string(r.at("success").get<int>()) + "/" +
         std::to_string(r.at("trials").get<int>());
}

}  // namespace

std::string FormatTable(const json& summary) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-16s %6s %8s %6s %6s %5s %9s %9s %7s  %s\n", "condition",
                "trials", "success%", "FP%", "FN%", "error", "SLAD_ms", "resolved", "descend",
                "thesis");
  out += line;
  for (const json& e : summary.at("experiments")) {
    for (const json& id : e.at("conditions")) {
      const json& c = summary.at("conditions").at(id.get<std::string>());
      const json& ms = c.at("slad_ms").at("mean");
      char ms_text[32] = "-";
      if (ms.is_number()) std::snprintf(ms_text, sizeof(ms_text), "%.1f", ms.get<double>());
      std::snprintf(line, sizeof(line), "%-16s %6d %8s %6s %6s %5d %9s %9s %7d  %s\n",
                    id.get<std::string>().c_str(), c.at("trials").get<int>(),
                    Percent(c.at("success_rate")).c_str(),
                    Percent(c.at("false_positive_rate")).c_str(),
                    Percent(c.at("false_negative_rate")).c_str(), c.at("error").get<int>(), ms_text,
                    ResolvableText(c).c_str(), c.at("unresolvable").at("descend").get<int>(),
                    c.at("thesis").get<std::string>().c_str());
      out += line;
    }
  }
  const json& t = summary.at("totals");
  std::snprintf(line, sizeof(line), "%-16s %6d %8s %6s %6s %5d %9s %9s %7d\n", "all",
                t.at("trials").get<int>(), Percent(t.at("success_rate")).c_str(),
                Percent(t.at("false_positive_rate")).c_str(),
                Percent(t.at("false_negative_rate")).c_str(), t.at("error").get<int>(), "",
                ResolvableText(t).c_str(), t.at("unresolvable").at("descend").get<int>());
  out += line;
  std::snprintf(line, sizeof(line),
                "resolved: successes of the trials this rig can resolve (the truth >= 0.3 m from "
                "the boundary, from <= 20 m): %s %%; descend: the rest's \"descend\" answers\n",
                Percent(t.at("resolvable").at("success_rate")).c_str());
  out += line;
  return out;
}

void SortRecords(std::vector<TrialRecord>* records) {
  std::stable_sort(records->begin(), records->end(),
                   [](const TrialRecord& a, const TrialRecord& b) {
                     const int ra = ConditionRank(a.experiment, a.value);
                     const int rb = ConditionRank(b.experiment, b.value);
                     return ra != rb ? ra < rb : a.trial < b.trial;
                   });
}

Status WriteTrials(const fs::path& path, const std::vector<TrialRecord>& records) {
  std::ofstream out(path);
  for (const TrialRecord& r : records)
    out << ToJson(r).dump() << "\n";
  if (!out) return MakeError(ErrorCode::kIoError, path.string() + ": cannot write");
  return Status::Ok();
}

Expected<std::string> WriteSummaryOutputs(const fs::path& dir,
                                          const std::vector<TrialRecord>& records,
                                          const CampaignInfo& info) {
  const json summary = Summarise(records, info);
  PALACE_RETURN_IF_ERROR(tools::WriteJsonFile(dir / "summary.json", summary));
  PALACE_RETURN_IF_ERROR(WriteCharts(dir, summary));
  return FormatTable(summary);
}

namespace {

// MergeShardDirs' state: the campaign so far, the file that set its parameters, where each
// (condition, trial) was found, and the experiments met.
struct ShardMerge {
  MergedCampaign merged;
  std::string first_file;
  std::map<std::pair<std::string, int>, std::string> seen;
  std::set<std::string> experiments;
};

// A record after the first must be of the first one's campaign.
Status CheckSameCampaign(const TrialRecord& r, const std::string& where, const ShardMerge& s) {
  const CampaignInfo& info = s.merged.info;
  const auto differs = [&](const char* what, long mine, long theirs) {
    return MakeError(ErrorCode::kInvalidArgument, where + ": " + what + " " + std::to_string(mine) +
                                                      " differs from " + std::to_string(theirs) +
                                                      " in " + s.first_file +
                                                      " (merge only shards of one campaign)");
  };
  if (r.campaign_seed != info.seed) return differs("campaign seed", r.campaign_seed, info.seed);
  if (r.trials_per_condition != info.trials_per_condition)
    return differs("trials per condition", r.trials_per_condition, info.trials_per_condition);
  if (r.pyramid_level != info.pyramid_level)
    return differs("pyramid level", r.pyramid_level, info.pyramid_level);
  if (r.frames != info.frames) return differs("frames", r.frames, info.frames);
  if (r.paths != info.paths) return differs("semi-global paths", r.paths, info.paths);
  if (r.exposure != info.exposure)
    return MakeError(ErrorCode::kInvalidArgument,
                     where + ": exposure '" + r.exposure + "' differs from '" + info.exposure +
                         "' in " + s.first_file + " (merge only shards of one campaign)");
  if (r.ground_texture != info.ground_texture)
    return MakeError(ErrorCode::kInvalidArgument, where + ": ground texture '" + r.ground_texture +
                                                      "' differs from '" + info.ground_texture +
                                                      "' in " + s.first_file +
                                                      " (merge only shards of one campaign)");
  if (r.noise_model != info.noise_model)
    return MakeError(ErrorCode::kInvalidArgument, where + ": noise model '" + r.noise_model +
                                                      "' differs from '" + info.noise_model +
                                                      "' in " + s.first_file +
                                                      " (merge only shards of one campaign)");
  return Status::Ok();
}

// One line's record (`where`: file and line) into the merge, checked: a known condition, the
// first record's campaign, a trial number within it, not seen before; its build noted (a
// warning when it is not the first one's).
Status AddShardRecord(TrialRecord r, const std::string& file, const std::string& where,
                      ShardMerge* s) {
  CampaignInfo& info = s->merged.info;
  if (ConditionRank(r.experiment, r.value) < 0 || r.condition != ConditionId(r.experiment, r.value))
    return MakeError(ErrorCode::kInvalidArgument,
                     where + ": unknown condition '" + r.condition + "'");
  if (s->first_file.empty()) {
    s->first_file = file;
    info.seed = r.campaign_seed;
    info.trials_per_condition = r.trials_per_condition;
    info.pyramid_level = r.pyramid_level;
    info.frames = r.frames;
    info.paths = r.paths;
    info.noise_model = r.noise_model;
    info.ground_texture = r.ground_texture;
    info.exposure = r.exposure;
  } else {
    PALACE_RETURN_IF_ERROR(CheckSameCampaign(r, where, *s));
  }
  if (r.trial < 0 || r.trial >= r.trials_per_condition)
    return MakeError(ErrorCode::kInvalidArgument, where + ": trial " + std::to_string(r.trial) +
                                                      " is outside 0.." +
                                                      std::to_string(r.trials_per_condition - 1));
  const auto key = std::make_pair(r.condition, r.trial);
  if (const auto it = s->seen.find(key); it != s->seen.end())
    return MakeError(ErrorCode::kInvalidArgument, where + ": trial " + std::to_string(r.trial) +
                                                      " of " + r.condition + " is also in " +
                                                      it->second + " (overlapping shards?)");
  s->seen[key] = where;
  const std::string build = r.palace_build.empty() ? "(not recorded)" : r.palace_build;
  if (std::find(info.palace_builds.begin(), info.palace_builds.end(), build) ==
      info.palace_builds.end()) {
    if (!info.palace_builds.empty())
      s->merged.warnings.push_back(where + ": built from " + build + ", " + s->first_file +
                                   " from " + info.palace_builds.front() +
                                   " (results may differ between the builds)");
    info.palace_builds.push_back(build);
  }
  s->experiments.insert(r.experiment);
  s->merged.records.push_back(std::move(r));
  return Status::Ok();
}

// DIR/trials.jsonl, line by line (blank lines skipped).
Status ReadShard(const std::string& dir, ShardMerge* s) {
  const fs::path file = fs::path(dir) / "trials.jsonl";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return MakeError(ErrorCode::kNotFound,
                     dir + ": no trials.jsonl (not a palace_campaign slad output folder)");
  std::ifstream in(file);
  if (!in) return MakeError(ErrorCode::kIoError, file.string() + ": cannot read");
  std::string text;
  int line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = file.string() + ":" + std::to_string(line_no);
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded())
      return MakeError(ErrorCode::kInvalidArgument, where + ": not a JSON object");
    auto r = TrialFromJson(j);
    if (!r) return r.error().WithContext(where);
    PALACE_RETURN_IF_ERROR(AddShardRecord(std::move(*r), file.string(), where, s));
  }
  s->merged.info.sources.push_back(dir);
  return Status::Ok();
}

// A warning for each condition of the merged experiments with fewer trials than the campaign's.
void WarnOfMissingTrials(MergedCampaign* m) {
  std::map<std::string, int> per_condition;
  for (const TrialRecord& r : m->records)
    ++per_condition[r.condition];
  for (const std::string& name : m->info.experiments)
    for (double v : FindExperiment(name)->values) {
      const std::string id = ConditionId(name, v);
      const int n = per_condition[id];
      if (n < m->info.trials_per_condition)
        m->warnings.push_back(id + " has " + std::to_string(n) + " of " +
                              std::to_string(m->info.trials_per_condition) +
                              " trials (a shard missing?)");
    }
}

}  // namespace

Expected<MergedCampaign> MergeShardDirs(const std::vector<std::string>& dirs) {
  if (dirs.empty())
    return MakeError(ErrorCode::kInvalidArgument, "give the shard folders to merge");
  ShardMerge s;
  for (const std::string& dir : dirs)
    PALACE_RETURN_IF_ERROR(ReadShard(dir, &s));
  MergedCampaign& m = s.merged;
  if (m.records.empty()) return MakeError(ErrorCode::kInvalidArgument, "the inputs hold no trials");
  SortRecords(&m.records);
  for (const Experiment& e : Experiments())
    if (s.experiments.count(e.name)) m.info.experiments.push_back(e.name);
  WarnOfMissingTrials(&m);
  return std::move(m);
}

}  // namespace palace::campaign
