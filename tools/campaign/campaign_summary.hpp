// A campaign's trials summed up per condition (summary.json), printed as a table beside the
// thesis's figures, and shards merged back into one campaign.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "trial_record.hpp"

namespace palace::campaign {

struct CampaignInfo {
  std::uint32_t seed = 1;
  int trials_per_condition = 1;
  int pyramid_level = 0;
  int frames = 1;                          // stereo frames averaged per trial
  int paths = 5;                           // semi-global matching paths of the stereo
  std::string noise_model = "measured";    // SLAD's noise model (TrialRecord::noise_model)
  std::string ground_texture;              // the lots' photograph ("": procedural)
  std::string exposure = "auto";           // the cameras' exposure (TrialRecord::exposure)
  std::vector<std::string> palace_builds;  // the sources the trials were built from, distinct
  std::string shard;                       // "2/4"; "" when the run covers every trial
  std::vector<std::string> sources;        // merge: the shard folders
  std::vector<std::string> experiments;    // canonical order
};

// summary.json: "campaign" (the info), "totals", "experiments" (in order, each with its
// condition ids and values) and "conditions" (per condition id: experiment, value, trials,
// success, false_positive, false_negative, error, the four rates (fractions of trials, null
// without trials), found, truth_safe_visible, slad_ms and stereo_ms {mean, min, max} over the
// trials that ran, and the thesis's finding), and "resolvable" / "unresolvable" (below). Every
// condition of the info's experiments is listed, with zero trials where none ran.
//
// Resolvable trials (issue 24): the truth at least 0.3 m from SLAD's decision boundary
// (TrialRecord::truth_margin_m) seen from at most 20 m: what this rig can be asked to get right.
// The rest may be answered "descend and look again" correctly; those answers are counted
// ("descend") beside their success.
bool Resolvable(const TrialRecord& record);
nlohmann::json Summarise(const std::vector<TrialRecord>& records, const CampaignInfo& info);

// The table printed to stdout: condition, trials, success %, FP %, FN %, errors, mean SLAD ms
// and the thesis's finding.
std::string FormatTable(const nlohmann::json& summary);

// Records in campaign order (experiment, condition value, trial).
void SortRecords(std::vector<TrialRecord>* records);

Status WriteTrials(const std::filesystem::path& path, const std::vector<TrialRecord>& records);
// summary.json, the charts and the table (returned) in `dir`.
Expected<std::string> WriteSummaryOutputs(const std::filesystem::path& dir,
                                          const std::vector<TrialRecord>& records,
                                          const CampaignInfo& info);

struct MergedCampaign {
  std::vector<TrialRecord> records;  // sorted
  CampaignInfo info;
  std::vector<std::string> warnings;  // conditions with trials missing
};
// Reads DIR/trials.jsonl of every folder. Refuses a folder without one, malformed lines
// (naming file and line), a (condition, trial) found twice, and records of different
// campaigns (seed, trials per condition, pyramid level, frames, paths or noise model differ).
// Shards built from different sources are merged with a warning naming them.
Expected<MergedCampaign> MergeShardDirs(const std::vector<std::string>& dirs);

}  // namespace palace::campaign
