// The SLAD experiments of thesis §4.1.3 as conditions of a Monte Carlo campaign: each
// experiment varies one variable from the nominal setting, a condition is one value of it
// ("height=20"), and trial t of a condition has a seed of its own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::campaign {

// §4.1.3's nominal setting: one safe area, 1.3 m obstacle spacing, a 400-cell grid, 80 %
// lighting, 12 m height, θc = −60° (cameras 30° from vertical) and a lander of 3.0 m base,
// 15° slope and 0.15 m roughness.
struct Nominal {
  static constexpr int kSafeAreas = 1;
  static constexpr double kSpacingM = 1.3;
  static constexpr int kGridCells = 400;
  static constexpr double kLightingPct = 80.0;
  static constexpr double kHeightM = 12.0;
  static constexpr double kCameraPitchDeg = -60.0;
  static constexpr double kBaseM = 3.0;
  static constexpr double kMaxSlopeDeg = 15.0;
  static constexpr double kMaxRoughnessM = 0.15;
};

struct Experiment {
  std::string name;    // "safe_areas"
  std::string figure;  // "4.16"
  std::string axis;    // the chart's x-axis label
  std::vector<double> values;
};

// safe_areas, spacing, grid, lighting, height, in this (canonical) order.
const std::vector<Experiment>& Experiments();
// The experiment called `name`, or nullptr.
const Experiment* FindExperiment(const std::string& name);
// Index in Experiments() (−1: unknown).
int ExperimentIndex(const std::string& name);

// One condition: an experiment at one value, everything else nominal.
struct Condition {
  std::string experiment;
  double value = 0;
  std::string id;  // "<experiment>=<value>", e.g. "height=20"

  int safe_areas = Nominal::kSafeAreas;
  double spacing_m = Nominal::kSpacingM;
  int grid_cells = Nominal::kGridCells;
  double lighting = Nominal::kLightingPct / 100.0;  // 0..1
  double height_m = Nominal::kHeightM;
};

std::string ConditionId(const std::string& experiment, double value);
Condition MakeCondition(const std::string& experiment, double value);
// The conditions of the named experiments, in canonical experiment order, each experiment's
// values in their order.
std::vector<Condition> ConditionsOf(const std::vector<std::string>& experiments);
// Index of a condition (experiment, value) in canonical order: experiment index · 100 + value
// index; −1 when unknown. Sorts records of merged shards.
int ConditionRank(const std::string& experiment, double value);

// "safe_areas,height" → the names, canonical order, no duplicates. Errors name the unknown
// experiment and list the known ones.
Expected<std::vector<std::string>> ParseExperimentList(const std::string& text);

// "--shard i/N", 1 ≤ i ≤ N.
struct Shard {
  int index = 1, count = 1;  // i, N
  bool Runs(long global_index) const { return global_index % count == index - 1; }
};
Expected<Shard> ParseShard(const std::string& text);

// The seed of trial t of a condition: FNV-1a over the campaign seed, the condition id and t,
// finished with a SplitMix64 mix; 32 bits.
std::uint32_t TrialSeed(std::uint32_t campaign_seed, const std::string& condition_id, int trial);

// Deterministic uniform numbers (SplitMix64; the same on every platform).
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : m_state(seed) {}
  std::uint64_t Next();
  double Uniform(double lo, double hi);  // [lo, hi)
 private:
  std::uint64_t m_state;
};

// What the thesis reports for a condition, one short line ("" where it gives nothing).
std::string ThesisReference(const Condition& condition);

}  // namespace palace::campaign
