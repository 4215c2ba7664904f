// The campaign's charts, drawn from summary.json with OpenCV (as thesis Figs 4.16–4.22):
// slad_<experiment>.png, stacked bars of success / false positive / false negative / error
// (% of trials) per condition value, and slad_grid_time.png, the mean SLAD time per frame
// against the grid size (Fig. 4.19) with the range of the trials.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"

namespace palace::campaign {

cv::Mat OutcomeChart(const nlohmann::json& summary, const nlohmann::json& experiment);
cv::Mat GridTimeChart(const nlohmann::json& summary, const nlohmann::json& grid_experiment);

// Writes one chart per experiment of the summary, and the time chart when it has "grid".
Status WriteCharts(const std::filesystem::path& dir, const nlohmann::json& summary);

}  // namespace palace::campaign
