// palace_bench_stereo: stereo accuracy on the Middlebury pairs of ../shared/data/stereo and
// speed at 640×480, palace against OpenCV StereoBM and StereoSGBM in one run (issue 4).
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
#include <string>
#include <vector>

#include "build_info.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  if (palace::tools::PrintVersion(argc, argv)) return 0;
  std::string data = PALACE_SHARED_DATA_DIR "/stereo", json_path;
  int repeats = 15, threads = 1;
  bool speed_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << "usage: palace_bench_stereo [--data DIR] [--json FILE] [--repeats N] "
                   "[--threads N] [--speed-only] [--version]\n"
                   "  --threads N  time the speed bench on N threads, every method (default 1;\n"
                   "               the accuracy figures are the same on any number)\n";
      return 0;
    }
    if (a == "--speed-only") {
      speed_only = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "palace_bench_stereo: " << a << " needs a value\n";
      return 2;
    }
    if (a == "--data")
      data = argv[++i];
    else if (a == "--json")
      json_path = argv[++i];
    else if (a == "--repeats")
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads") {
      threads = std::atoi(argv[++i]);
      if (threads < 1 || threads > 64) {
        std::cerr << "palace_bench_stereo: --threads must be 1..64\n";
        return 2;
      }
    } else {
      std::cerr << "palace_bench_stereo: unknown option " << a << "\n";
      return 2;
    }
  }
  cv::setNumThreads(1);
  const std::vector<std::pair<std::string, Method>> methods = {{"palace", RunPalaceSgm},
                                                               {"palace-3paths", RunPalaceSgm3},
                                                               {"palace-block", RunPalace},
                                                               {"StereoBM", RunBm},
                                                               {"StereoSGBM", RunSgbm}};
  json report;
  std::map<std::string, Scores> mean;
  if (!speed_only) {
    std::printf("%-11s %-13s %8s %8s %8s %12s\n", "pair", "method", "density", "bad-1", "bad-2",
                "bad-2 (all)");
    int pairs = 0;
    for (const Pair& p : kPairs) {
      cv::Mat l = cv::imread(data + "/" + p.left, cv::IMREAD_GRAYSCALE);
      cv::Mat r = cv::imread(data + "/" + p.right, cv::IMREAD_GRAYSCALE);
      cv::Mat truth = LoadTruth(data, p);
      if (l.empty() || r.empty() || truth.empty()) {
        std::cerr << "palace_bench_stereo: cannot read " << p.name << " under " << data << "\n";
        return 1;
      }
      const int D = DisparityRange(truth);
      ++pairs;
      for (const auto& [name, run] : methods) {
        const Scores s = Score(run(l, r, D), truth);
        std::printf("%-11s %-13s %7.1f%% %7.2f%% %7.2f%% %11.2f%%\n", p.name.c_str(), name.c_str(),
                    100 * s.density, 100 * s.bad1, 100 * s.bad2, 100 * s.bad2_all);
        report["pairs"][p.name][name] = {{"density", s.density},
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
      report["mean"][name] = {{"density", m.density / n},
                              {"bad1", m.bad1 / n},
                              {"bad2", m.bad2 / n},
                              {"bad2_all", m.bad2_all / n}};
    }
  }

  // Speed: 640×480 from Motorcycle, 96 disparities, `threads` threads (one by default).
  cv::setNumThreads(threads);
  cv::Mat l = cv::imread(data + "/Motorcycle/motorcycle_left.png", cv::IMREAD_GRAYSCALE);
  cv::Mat r = cv::imread(data + "/Motorcycle/motorcycle_right.png", cv::IMREAD_GRAYSCALE);
  const cv::Rect crop(50, 10, 640, 480);
  l = l(crop).clone();
  r = r(crop).clone();
  auto pipeline = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, true, 5, threads));
  auto block = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, false, 5, threads));
  // The default without its sub-pixel refinement: the matcher's own share.
  palace::stereo::DisparityOptions fit_options = PalaceOptions(96, true, 5, threads);
  fit_options.refine.window_px = 0;
  auto fit_only = palace::stereo::RectifiedDisparity::Create(fit_options);
  auto three = palace::stereo::RectifiedDisparity::Create(PalaceOptions(96, true, 3, threads));
  if (!pipeline || !block || !fit_only || !three) {
    std::cerr << "palace_bench_stereo: bad palace options\n";
    return 1;
  }
  cv::Mat out;
  palace::stereo::StageTimes stages, block_stages, fit_stages, three_stages;
  auto bm = cv::StereoBM::create(96, 9);
  bm->setUniquenessRatio(10);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(2);
  auto sgbm =
      cv::StereoSGBM::create(0, 96, 5, 200, 800, 1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  const std::vector<double> ms = InterleavedMedianMs(
      {[&] { (void)pipeline->Compute(l, r, &out, &stages); },
       [&] { (void)block->Compute(l, r, &out, &block_stages); }, [&] { bm->compute(l, r, out); },
       [&] { sgbm->compute(l, r, out); }, [&] { (void)fit_only->Compute(l, r, &out, &fit_stages); },
       [&] { (void)three->Compute(l, r, &out, &three_stages); }},
      repeats);
  const double palace_ms = ms[0], block_ms = ms[1], bm_ms = ms[2], sgbm_ms = ms[3];
  const double fit_ms = ms[4], three_ms = ms[5];
  if (threads == 1)
    std::printf("\nspeed, 640x480, 96 disparities, one thread (median of %d)\n", repeats);
  else
    std::printf("\nspeed, 640x480, 96 disparities, %d threads for every method (median of %d)\n",
                threads, repeats);
  auto row = [&](const char* name, double t_ms, const palace::stereo::StageTimes& st) {
    std::printf(
        "%-15s %9.2f ms  %5.2fx StereoBM   (prefilter %.2f, matching %.2f, refine %.2f ms)\n", name,
        t_ms, t_ms / bm_ms, st.prefilter_ms, st.disparity_ms, st.refine_ms);
  };
  row("palace", palace_ms, stages);
  row("palace-block", block_ms, block_stages);
  row("palace-norefine", fit_ms, fit_stages);
  row("palace-3paths", three_ms, three_stages);
  std::printf("%-15s %9.2f ms  %5.2fx\n", "StereoBM", bm_ms, 1.0);
  std::printf("%-15s %9.2f ms  %5.2fx StereoBM\n", "StereoSGBM", sgbm_ms, sgbm_ms / bm_ms);
  // Heap allocations of one more frame, each method warm (the flight loop's should be none).
  auto allocations = [&](const std::function<void()>& frame) {
    palace::tools::StartCountingAllocations();
    frame();
    return palace::tools::StopCountingAllocations();
  };
  const long palace_allocs = allocations([&] { (void)pipeline->Compute(l, r, &out, &stages); });
  const long bm_allocs = allocations([&] { bm->compute(l, r, out); });
  const long sgbm_allocs = allocations([&] { sgbm->compute(l, r, out); });
  std::printf(
      "heap allocations per frame (malloc and operator new, warm): palace %ld, StereoBM %ld, "
      "StereoSGBM %ld\n",
      palace_allocs, bm_allocs, sgbm_allocs);
  report["allocations_per_frame"] = {
      {"palace", palace_allocs}, {"StereoBM", bm_allocs}, {"StereoSGBM", sgbm_allocs}};
  report["speed_threads"] = threads;
  report["speed_ms"] = {{"palace", palace_ms},       {"palace-block", block_ms},
                        {"palace-norefine", fit_ms}, {"palace-3paths", three_ms},
                        {"StereoBM", bm_ms},         {"StereoSGBM", sgbm_ms}};
  if (!json_path.empty()) std::ofstream(json_path) << report.dump(2) << "\n";
  return 0;
}
