#include "experiments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cli_args.hpp"

namespace palace::campaign {

const std::vector<Experiment>& Experiments() {
  static const std::vector<Experiment> kExperiments = {
      {"safe_areas", "4.16", "number of safe areas", {0, 1, 2, 3}},
      {"spacing", "4.17", "obstacle spacing (% of lander base)", {80, 90, 100, 110, 120}},
      {"grid", "4.18", "elevation grid size N (cells)", {100, 200, 300, 400, 500}},
      {"lighting", "4.20", "lighting (%)", {0, 25, 50, 75, 100}},
      {"height", "4.22", "height above ground (m)", {10, 15, 20, 25, 30}},
  };
  return kExperiments;
}

int ExperimentIndex(const std::string& name) {
  const auto& all = Experiments();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].name == name) return static_cast<int>(i);
  return -1;
}

const Experiment* FindExperiment(const std::string& name) {
  const int i = ExperimentIndex(name);
  return i < 0 ? nullptr : &Experiments()[static_cast<std::size_t>(i)];
}

std::string ConditionId(const std::string& experiment, double value) {
  char text[64];
  if (value == std::round(value))
    std::snprintf(text, sizeof(text), "%.0f", value);
  else
    std::snprintf(text, sizeof(text), "%g", value);
  return experiment + "=" + text;
}

Condition MakeCondition(const std::string& experiment, double value) {
  Condition c;
  c.experiment = experiment;
  c.value = value;
  c.id = ConditionId(experiment, value);
  if (experiment == "safe_areas") {
    c.safe_areas = static_cast<int>(value);
  } else if (experiment == "spacing") {
    c.safe_areas = 0;  // Fig. 4.17: the field alone, so below 100 % nothing is safe
    c.spacing_m = value / 100.0 * Nominal::kBaseM;
  } else if (experiment == "grid") {
    c.grid_cells = static_cast<int>(value);
  } else if (experiment == "lighting") {
    c.lighting = value / 100.0;
  } else if (experiment == "height") {
    c.height_m = value;
  }
  return c;
}

std::vector<Condition> ConditionsOf(const std::vector<std::string>& experiments) {
  std::vector<Condition> out;
  for (const Experiment& e : Experiments()) {
    if (std::find(experiments.begin(), experiments.end(), e.name) == experiments.end()) continue;
    for (double v : e.values)
      out.push_back(MakeCondition(e.name, v));
  }
  return out;
}

int ConditionRank(const std::string& experiment, double value) {
  const int e = ExperimentIndex(experiment);
  if (e < 0) return -1;
  const auto& values = Experiments()[static_cast<std::size_t>(e)].values;
  const auto it = std::find(values.begin(), values.end(), value);
  if (it == values.end()) return -1;
  return e * 100 + static_cast<int>(it - values.begin());
}

Expected<std::vector<std::string>> ParseExperimentList(const std::string& text) {
  std::vector<bool> chosen(Experiments().size(), false);
  bool any = false;
  for (const std::string& name : tools::SplitList(text)) {
    const int i = ExperimentIndex(name);
    if (i < 0) {
      std::string known;
      for (const Experiment& e : Experiments())
        known += (known.empty() ? "" : ", ") + e.name;
      return MakeError(ErrorCode::kInvalidArgument,
                       "--experiments: unknown experiment '" + name + "' (known: " + known + ")");
    }
    chosen[static_cast<std::size_t>(i)] = true;
    any = true;
  }
  if (!any) return MakeError(ErrorCode::kInvalidArgument, "--experiments: the list is empty");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < chosen.size(); ++i)
    if (chosen[i]) out.push_back(Experiments()[i].name);
  return out;
}

Expected<Shard> ParseShard(const std::string& text) {
  const auto bad = [&text] {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--shard: '" + text + "' is not i/N with 1 <= i <= N (e.g. 2/4)");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) return bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  if (a.empty() || b.empty() || a.size() > 6 || b.size() > 6 ||
      a.find_first_not_of("0123456789") != std::string::npos ||
      b.find_first_not_of("0123456789") != std::string::npos)
    return bad();
  Shard s;
  s.index = std::atoi(a.c_str());
  s.count = std::atoi(b.c_str());
  if (s.index < 1 || s.count < 1 || s.index > s.count) return bad();
  return s;
}

namespace {

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

std::uint64_t FnvBytes(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

std::uint64_t Mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

std::uint32_t TrialSeed(std::uint32_t campaign_seed, const std::string& condition_id, int trial) {
  // Bytes in a fixed (little-endian) order, so the seed is the same on every platform.
  std::uint64_t h = kFnvOffset;
  for (int i = 0; i < 4; ++i) {
    const unsigned char b = static_cast<unsigned char>((campaign_seed >> (8 * i)) & 0xffu);
    h = FnvBytes(h, &b, 1);
  }
  h = FnvBytes(h, condition_id.data(), condition_id.size());
  const auto t = static_cast<std::uint32_t>(trial);
  for (int i = 0; i < 4; ++i) {
    const unsigned char b = static_cast<unsigned char>((t >> (8 * i)) & 0xffu);
    h = FnvBytes(h, &b, 1);
  }
  return static_cast<std::uint32_t>(Mix64(h) >> 32);
}

std::uint64_t SplitMix::Next() {
  m_state += 0x9e3779b97f4a7c15ull;
  return Mix64(m_state);
}

double SplitMix::Uniform(double lo, double hi) {
  const double u = static_cast<double>(Next() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

std::string ThesisReference(const Condition& c) {
  const double v = c.value;
  if (c.experiment == "safe_areas")
    return v == 0 ? "~90% success overall, ~15% FP (Fig 4.16)" : "~90% success overall (Fig 4.16)";
  if (c.experiment == "spacing") {
    if (v == 100) return "a mix of outcomes (Fig 4.17)";
    return v < 100 ? "no safe site; 80-90% success (Fig 4.17)" : "80-90% success (Fig 4.17)";
  }
  if (c.experiment == "grid")
    return v >= 350 ? "works: N >= 350 needed (Fig 4.18)"
                    : "too coarse: N >= 350 needed (Fig 4.18)";
  if (c.experiment == "lighting") return "independent of lighting, high FP (Fig 4.20)";
  if (c.experiment == "height")
    return v > 12 ? "~0% success above 12 m at 0.15 m (Fig 4.22)"
                  : "works at 12 m and below (Fig 4.22)";
  return "";
}

}  // namespace palace::campaign
