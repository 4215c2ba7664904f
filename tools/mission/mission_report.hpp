// palace_mission --simulate's report: mission_report.json (the outcome, the phase timeline,
// the position estimate's error against the truth, the 10 Hz loop's latency) and
// mission_report.png (the ground track over the lot's elevation map with the nominal point,
// the chosen site and the touchdown; each SLAD picture with its answer; height and estimate
// error over time).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "palace/mission/mission_plan.hpp"
#include "palace/sim/world.hpp"
#include "palace/sim_mission/mission_run.hpp"

namespace palace::tools {

// The q-quantile (0..1) of v, nearest rank; NaN for none.
double Percentile(std::vector<double> v, double q);

// The vision estimates against the truth: the horizontal error's rms and maximum, and its
// drift (the largest horizontal change from the first estimate's error: the estimates keep the
// GPS error of the site's picture by design, the drift is what moved). Zeros without estimates.
struct EstimateErrorStats {
  std::size_t count = 0;
  double horizontal_rms_m = 0, horizontal_max_m = 0, drift_max_m = 0;
};
EstimateErrorStats SummariseEstimateErrors(const std::vector<sim_mission::EstimateError>& errors);

nlohmann::json MissionReportJson(const sim_mission::MissionRunResult& result,
                                 const mission::MissionPlan& plan);
Status WriteMissionReportPng(const std::filesystem::path& path, const sim::World& world,
                             const sim_mission::MissionRunResult& result,
                             const mission::MissionPlan& plan);

}  // namespace palace::tools
