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

nlohmann::json MissionReportJson(const sim_mission::MissionRunResult& result,
                                 const mission::MissionPlan& plan);
Status WriteMissionReportPng(const std::filesystem::path& path, const sim::World& world,
                             const sim_mission::MissionRunResult& result,
                             const mission::MissionPlan& plan);

}  // namespace palace::tools
