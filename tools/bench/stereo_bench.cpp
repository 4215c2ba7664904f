// palace_bench_stereo: stereo accuracy on the Middlebury pairs of ../shared/data/stereo and
// speed at 640×480, palace against OpenCV StereoBM and StereoSGBM in one run: the figures of
// docs/stereo.md's targets (bad-2 of estimates at most StereoBM's, bad-2 with holes as errors at
// most StereoSGBM's).
//
// Accuracy, per pair and averaged: density (estimated / ground-truth pixels), bad-1 and bad-2
// among the pixels each method estimated, and bad-2 over all ground-truth pixels with holes
// counted as errors. Disparity range per pair: the ground truth's maximum rounded up to 16.
// Speed: the same 640×480 pair (Motorcycle, cropped), 96 disparities, one thread, median of
// repeated runs; ratios to StereoBM. "palace" is the default (semi-global, census);
// "palace-block" the block-matching mode (SAD on LoG, JPL's method); "palace-3paths" the default
// without the semi-global diagonals. `--threads N` times every method on N threads instead
// (palace's row bands; OpenCV's own pool, cv::setNumThreads), for the flight computer's cores.
//
//   palace_bench_stereo [--data DIR] [--json FILE] [--repeats N] [--threads N] [--speed-only]
//                       [--version]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "heap_count.hpp"
#include "middlebury.hpp"
#include "palace/core/pfm.hpp"
#include "palace/stereo/disparity_pipeline.hpp"

namespace {

using json = nlohmann::json;
using namespace palace::bench;
using Method = std::function<cv::Mat(const cv::Mat&, const cv::Mat&, int)>;

palace::stereo::DisparityOptions PalaceOptions(int D, bool semi_global, int paths = 5,
                                               int threads = 1) {
  palace::stereo::DisparityOptions o;
  o.match.max_disparity = D;
  o.match.threads = threads;
  o.refine.threads = threads;
  o.prefilter.threads = threads;
  o.match.paths = paths;
  if (!semi_global) {  // palace's block-matching mode: SAD on LoG, as JPL's
    o.match.mode = palace::stereo::MatchMode::kBlock;
    o.match.cost = palace::stereo::MatchCost::kSad;
    o.match.window_px = 9;
    o.match.texture_threshold = 4;
  }
  if (const char* c = std::getenv("PALACE_CENSUS"))
    o.match.cost =
        std::atoi(c) ? palace::stereo::MatchCost::kCensus : palace::stereo::MatchCost::kSad;
  if (const char* w = std::getenv("PALACE_WINDOW")) o.match.window_px = std::atoi(w);
  if (const char* u = std::getenv("PALACE_UNIQ")) o.match.uniqueness_pct = std::atoi(u);
  if (const char* t = std::getenv("PALACE_TEXTURE")) o.match.texture_threshold = std::atoi(t);
  if (const char* p = std::getenv("PALACE_P1")) o.match.p1 = std::atoi(p);
  if (const char* p = std::getenv("PALACE_P2")) o.match.p2 = std::atoi(p);
  if (const char* p = std::getenv("PALACE_LR")) o.match.lr_max_diff_px = std::atoi(p);
  if (const char* p = std::getenv("PALACE_SPECKLE")) o.match.speckle_window_px = std::atoi(p);
  return o;
}

cv::Mat RunPalaceWith(const palace::stereo::DisparityOptions& o, const cv::Mat& l,
                      const cv::Mat& r) {
  auto pipeline = palace::stereo::RectifiedDisparity::Create(o);
  cv::Mat d;
  if (!pipeline || !(*pipeline).Compute(l, r, &d))
    return cv::Mat(l.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  return d;
}

cv::Mat RunPalaceSgm(const cv::Mat& l, const cv::Mat& r, int D) {
  return RunPalaceWith(PalaceOptions(D, true), l, r);
}

cv::Mat RunPalaceSgm3(const cv::Mat& l, const cv::Mat& r, int D) {
  return RunPalaceWith(PalaceOptions(D, true, 3), l, r);
}

cv::Mat RunPalace(const cv::Mat& l, const cv::Mat& r, int D) {
  return RunPalaceWith(PalaceOptions(D, false), l, r);
}

// Median ms of each function over `repeats` rounds. Each round runs every function once, in
// turn, so the machine's drift (±30 % here over a minute) falls on all of them alike and the
// ratios hold even when the absolute times wander.
std::vector<double> InterleavedMedianMs(const std::vector<std::function<void()>>& fs, int repeats) {
  std::vector<std::vector<double>> ms(fs.size());
  for (const auto& f : fs)
    f();  // warm-up: buffers, caches
  for (int i = 0; i < repeats; ++i) {
    for (std::size_t j = 0; j < fs.size(); ++j) {
      const auto t0 = std::chrono::steady_clock::now();
      fs[j]();
      ms[j].push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  std::vector<double> median;
  for (auto& m : ms) {
    std::sort(m.begin(), m.end());
    median.push_back(m[m.size() / 2]);
  }
  return median;
}

constexpr const char* kStereoBenchUsage =
    "usage: palace_bench_stereo [--data DIR] [--json FILE] [--repeats N] "
    "[--threads N] [--speed-only] [--version]\n"
    "  --threads N  time the speed bench on N threads, every method (default 1;\n"
    "               the accuracy figures are the same on any number)\n";

struct StereoBenchArgs {
  std::string data = PALACE_SHARED_DATA_DIR "/stereo";
  std::string json_path;
  int repeats = 15;
  int threads = 1;
  bool speed_only = false;
};

// The command line (the shared parser, cli.hpp); an exit code when the run stops here.
std::optional<int> ParseStereoBenchArgs(int argc, char** argv, StereoBenchArgs* a) {
  auto tool_args =
      palace::tools::ParseToolArgs(argc, argv, kStereoBenchUsage,
                                   {"data", "json", "repeats", "threads"}, {"help", "speed-only"});
  if (tool_args.exit_code) return tool_args.exit_code;
  const palace::tools::CliArgs& args = tool_args.args;
  a->data = args.Get("data", a->data);
  a->json_path = args.Get("json");
  a->speed_only = args.Has("speed-only");
  if (args.Has("repeats")) a->repeats = std::max(1, std::atoi(args.Get("repeats").c_str()));
  if (args.Has("threads")) {
    a->threads = std::atoi(args.Get("threads").c_str());
    if (a->threads < 1 || a->threads > 64)
      return palace::tools::Fail("--threads must be 1..64", palace::tools::kExitUsage);
  }
  return std::nullopt;
}

using NamedMethods = std::vector<std::pair<std::string, Method>>;

// Accuracy on every pair, each method's scores and their means over the set: a table and
// report["pairs"], report["mean"].
int RunAccuracy(const std::string& data, const NamedMethods& methods, json* report) {
  std::map<std::string, Scores> mean;
  std::printf("%-11s %-13s %8s %8s %8s %12s\n", "pair", "method", "density", "bad-1", "bad-2",
              "bad-2 (all)");
  int pairs = 0;
  for (const Pair& p : kPairs) {
    cv::Mat l = cv::imread(data + "/" + p.left, cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(data + "/" + p.right, cv::IMREAD_GRAYSCALE);
    cv::Mat truth = LoadTruth(data, p);
    if (l.empty() || r.empty() || truth.empty())
      return palace::tools::Fail("cannot read " + p.name + " under " + data);
    const int D = DisparityRange(truth);
    ++pairs;
    for (const auto& [name, run] : methods) {
      const Scores s = Score(run(l, r, D), truth);
      std::printf("%-11s %-13s %7.1f%% %7.2f%% %7.2f%% %11.2f%%\n", p.name.c_str(), name.c_str(),
                  100 * s.density, 100 * s.bad1, 100 * s.bad2, 100 * s.bad2_all);
      (*report)["pairs"][p.name][name] = {{"density", s.density},
                                          {"bad1", s.bad1},
                                          {"bad2", s.bad2},
                                          {"bad2_all", s.bad2_all},
                                          {"num_disparities", D}};
      Scores& m = mean[name];
      m.density += s.density;
      m.bad1 += s.bad1;
      m.bad2 += s.bad2;
      m.bad2_all += s.bad2_all;
    }
  }
  std::printf("\n%-23s %8s %8s %8s %12s\n", "mean over the set", "density", "bad-1", "bad-2",
              "bad-2 (all)");
  for (const auto& [name, run] : methods) {
    Scores m = mean[name];
    const double n = pairs;
    std::printf("%-23s %7.1f%% %7.2f%% %7.2f%% %11.2f%%\n", name.c_str(), 100 * m.density / n,
                100 * m.bad1 / n, 100 * m.bad2 / n, 100 * m.bad2_all / n);
    (*report)["mean"][name] = {{"density", m.density / n},
                               {"bad1", m.bad1 / n},
                               {"bad2", m.bad2 / n},
                               {"bad2_all", m.bad2_all / n}};
  }
  return palace::tools::kExitOk;
}

// What the speed bench times: palace (the default), its block-matching mode, the default
// without its sub-pixel refinement (the matcher's own share) and without the diagonals;
// OpenCV's StereoBM and StereoSGBM.
struct SpeedContenders {
  std::optional<palace::stereo::RectifiedDisparity> pipeline, block, fit_only, three;
  cv::Ptr<cv::StereoBM> bm;
  cv::Ptr<cv::StereoSGBM> sgbm;
  cv::Mat out;  // the disparity every one writes: allocated by the first, reused after
};

int MakeSpeedContenders(int threads, SpeedContenders* c) {
  auto pipeline = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, true, 5, threads));
  auto block = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, false, 5, threads));
  palace::stereo::DisparityOptions fit_options = PalaceOptions(96, true, 5, threads);
  fit_options.refine.window_px = 0;
  auto fit_only = palace::stereo::RectifiedDisparity::Create(fit_options);
  auto three = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, true, 3, threads));
  if (!pipeline || !block || !fit_only || !three) return palace::tools::Fail("bad palace options");
  c->pipeline.emplace(std::move(*pipeline));
  c->block.emplace(std::move(*block));
  c->fit_only.emplace(std::move(*fit_only));
  c->three.emplace(std::move(*three));
  c->bm = cv::StereoBM::create(96, 9);
  c->bm->setUniquenessRatio(10);
  c->bm->setSpeckleWindowSize(100);
  c->bm->setSpeckleRange(2);
  c->sgbm =
      cv::StereoSGBM::create(0, 96, 5, 200, 800, 1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  return palace::tools::kExitOk;
}

// Median ms of each contender and palace's stage times.
struct SpeedTimes {
  double palace_ms = 0, block_ms = 0, bm_ms = 0, sgbm_ms = 0, fit_ms = 0, three_ms = 0;
  palace::stereo::StageTimes stages, block_stages, fit_stages, three_stages;
};

SpeedTimes TimeContenders(SpeedContenders* c, const cv::Mat& l, const cv::Mat& r, int repeats) {
  SpeedTimes t;
  cv::Mat& out = c->out;
  const std::vector<double> ms =
      InterleavedMedianMs({[&] { (void)c->pipeline->Compute(l, r, &out, &t.stages); },
                           [&] { (void)c->block->Compute(l, r, &out, &t.block_stages); },
                           [&] { c->bm->compute(l, r, out); }, [&] { c->sgbm->compute(l, r, out); },
                           [&] { (void)c->fit_only->Compute(l, r, &out, &t.fit_stages); },
                           [&] { (void)c->three->Compute(l, r, &out, &t.three_stages); }},
                          repeats);
  t.palace_ms = ms[0];
  t.block_ms = ms[1];
  t.bm_ms = ms[2];
  t.sgbm_ms = ms[3];
  t.fit_ms = ms[4];
  t.three_ms = ms[5];
  return t;
}

void PrintSpeed(const SpeedTimes& t, int threads, int repeats) {
  if (threads == 1)
    std::printf("\nspeed, 640x480, 96 disparities, one thread (median of %d)\n", repeats);
  else
    std::printf("\nspeed, 640x480, 96 disparities, %d threads for every method (median of %d)\n",
                threads, repeats);
  auto row = [&](const char* name, double t_ms, const palace::stereo::StageTimes& st) {
    std::printf(
        "%-15s %9.2f ms  %5.2fx StereoBM   (prefilter %.2f, matching %.2f, refine %.2f ms)\n", name,
        t_ms, t_ms / t.bm_ms, st.prefilter_ms, st.disparity_ms, st.refine_ms);
  };
  row("palace", t.palace_ms, t.stages);
  row("palace-block", t.block_ms, t.block_stages);
  row("palace-norefine", t.fit_ms, t.fit_stages);
  row("palace-3paths", t.three_ms, t.three_stages);
  std::printf("%-15s %9.2f ms  %5.2fx\n", "StereoBM", t.bm_ms, 1.0);
  std::printf("%-15s %9.2f ms  %5.2fx StereoBM\n", "StereoSGBM", t.sgbm_ms, t.sgbm_ms / t.bm_ms);
}

// Heap allocations of one more frame, each method warm (the flight loop's should be none).
json CountFrameAllocations(SpeedContenders* c, const cv::Mat& l, const cv::Mat& r) {
  cv::Mat& out = c->out;
  palace::stereo::StageTimes stages;
  auto allocations = [&](const std::function<void()>& frame) {
    palace::tools::StartCountingAllocations();
    frame();
    return palace::tools::StopCountingAllocations();
  };
  const long palace_allocs = allocations([&] { (void)c->pipeline->Compute(l, r, &out, &stages); });
  const long bm_allocs = allocations([&] { c->bm->compute(l, r, out); });
  const long sgbm_allocs = allocations([&] { c->sgbm->compute(l, r, out); });
  std::printf(
      "heap allocations per frame (malloc and operator new, warm): palace %ld, StereoBM %ld, "
      "StereoSGBM %ld\n",
      palace_allocs, bm_allocs, sgbm_allocs);
  return {{"palace", palace_allocs}, {"StereoBM", bm_allocs}, {"StereoSGBM", sgbm_allocs}};
}

// Speed: 640×480 from Motorcycle, 96 disparities, `threads` threads (one by default).
int RunSpeed(const StereoBenchArgs& a, json* report) {
  cv::setNumThreads(a.threads);
  cv::Mat l = cv::imread(a.data + "/Motorcycle/motorcycle_left.png", cv::IMREAD_GRAYSCALE);
  cv::Mat r = cv::imread(a.data + "/Motorcycle/motorcycle_right.png", cv::IMREAD_GRAYSCALE);
  const cv::Rect crop(50, 10, 640, 480);
  l = l(crop).clone();
  r = r(crop).clone();
  SpeedContenders contenders;
  if (const int code = MakeSpeedContenders(a.threads, &contenders); code != palace::tools::kExitOk)
    return code;
  const SpeedTimes t = TimeContenders(&contenders, l, r, a.repeats);
  PrintSpeed(t, a.threads, a.repeats);
  (*report)["allocations_per_frame"] = CountFrameAllocations(&contenders, l, r);
  (*report)["speed_threads"] = a.threads;
  (*report)["speed_ms"] = {{"palace", t.palace_ms},       {"palace-block", t.block_ms},
                           {"palace-norefine", t.fit_ms}, {"palace-3paths", t.three_ms},
                           {"StereoBM", t.bm_ms},         {"StereoSGBM", t.sgbm_ms}};
  return palace::tools::kExitOk;
}

int Run(int argc, char** argv) {
  StereoBenchArgs a;
  if (const std::optional<int> stop = ParseStereoBenchArgs(argc, argv, &a)) return *stop;
  cv::setNumThreads(1);
  const NamedMethods methods = {{"palace", RunPalaceSgm},
                                {"palace-3paths", RunPalaceSgm3},
                                {"palace-block", RunPalace},
                                {"StereoBM", RunBm},
                                {"StereoSGBM", RunSgbm}};
  json report;
  if (!a.speed_only) {
    if (const int code = RunAccuracy(a.data, methods, &report); code != palace::tools::kExitOk)
      return code;
  }
  if (const int code = RunSpeed(a, &report); code != palace::tools::kExitOk) return code;
  if (!a.json_path.empty())
    PALACE_TOOL_CHECK(palace::tools::WriteJsonFile(a.json_path, report),
                      palace::tools::kExitFailure);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_bench_stereo", argc, argv, Run);
}
