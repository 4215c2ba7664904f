// Tracker speed and accuracy, against OpenCV's matcher and the thesis's figures (docs/tracking.md,
// "Measured" and "Real images"; thesis §4.2.4: 21/81 windows, 2–3 ms a frame on a 3.3 GHz P4,
// 60–70 ms on the RMAX).
//   palace_bench_track [--benchmark_* options]   Google Benchmark, one thread (OpenCV's too):
//     BM_MatchPalace      NccMatcher::Match: one 21 px template over an 81 px window of aero1
//     BM_MatchOpenCv      cv::matchTemplate(TM_CCOEFF_NORMED) + cv::minMaxLoc, same windows
//     BM_MatchRatio       both alternately in one loop: counters palace_us, opencv_us, ratio
//     BM_TrackerUpdate    FeatureTracker::Update, the feature and 6 supports, hover frames;
//                         counter allocs: heap allocations per frame after the first
//   palace_bench_track --real-images [--json FILE]   (the shared command-line layer, cli.hpp)
//     mean and final error against exact truth of palace (hybrid, the predictions given) and of
//     the thesis's tracker with OpenCV (matchTemplate, integer peak, replace each frame) on
//     synthetic warps of aero1.jpg (hover jitter, 4× zoom, 30° yaw, brightness) and on the
//     graffiti pair 1 → 3 with its homography; a table and JSON.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "build_info.hpp"
#include "cli.hpp"
#include "heap_count.hpp"
#include "track_sequences.hpp"

namespace {

using namespace palace;
using namespace palace::track;

const char kAero1[] = PALACE_SHARED_DATA_DIR "/track/opencv_aero_pair/aero1.jpg";
const char kGraf[] = PALACE_SHARED_DATA_DIR "/track/opencv_graf_homography_GT/";

const cv::Mat& Aero1() {
  static const cv::Mat grey = cv::imread(kAero1, cv::IMREAD_GRAYSCALE);
  return grey;
}

// Templates and windows: 16 features of aero1, each matched over the 81 px window round it.
struct MatchCase {
  cv::Mat tmpl_u8;
  cv::Mat tmpl_f;
  Eigen::Vector2i centre;
};

const std::vector<MatchCase>& Cases() {
  static const std::vector<MatchCase> cases = [] {
    std::vector<MatchCase> out;
    const cv::Mat& g = Aero1();
    if (g.empty()) return out;
    for (int i = 0; i < 16; ++i) {
      const int x = 80 + (i % 4) * 140, y = 80 + (i / 4) * 100;
      MatchCase c;
      c.tmpl_u8 = g(cv::Rect(x - 10 + 3, y - 10 - 2, 21, 21)).clone();
      c.tmpl_u8.convertTo(c.tmpl_f, CV_32F);
      c.centre = Eigen::Vector2i(x, y);
      out.push_back(c);
    }
    return out;
  }();
  return cases;
}

void BM_MatchPalace(benchmark::State& state) {
  const auto& cases = Cases();
  if (cases.empty()) return state.SkipWithError("cannot read aero1.jpg");
  NccMatcher m;
  m.Reserve(21, 81);
  NccPeak peak;
  std::size_t i = 0;
  for (auto _ : state) {
    const MatchCase& c = cases[i++ % cases.size()];
    m.SetTemplate(c.tmpl_f.ptr<float>(), 21);
    benchmark::DoNotOptimize(m.Match(Aero1(), c.centre, 81, &peak));
    benchmark::DoNotOptimize(peak);
  }
}
BENCHMARK(BM_MatchPalace)->Unit(benchmark::kMicrosecond);

void MatchOpenCv(const MatchCase& c, cv::Mat* scores, cv::Point* loc) {
  const cv::Rect window(c.centre.x() - 40, c.centre.y() - 40, 81, 81);
  cv::matchTemplate(Aero1()(window), c.tmpl_u8, *scores, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::minMaxLoc(*scores, nullptr, &best, nullptr, loc);
}

void BM_MatchOpenCv(benchmark::State& state) {
  const auto& cases = Cases();
  if (cases.empty()) return state.SkipWithError("cannot read aero1.jpg");
  cv::Mat scores;
  cv::Point loc;
  std::size_t i = 0;
  for (auto _ : state) {
    MatchOpenCv(cases[i++ % cases.size()], &scores, &loc);
    benchmark::DoNotOptimize(loc);
  }
}
BENCHMARK(BM_MatchOpenCv)->Unit(benchmark::kMicrosecond);

void BM_MatchRatio(benchmark::State& state) {
  const auto& cases = Cases();
  if (cases.empty()) return state.SkipWithError("cannot read aero1.jpg");
  NccMatcher m;
  m.Reserve(21, 81);
  NccPeak peak;
  cv::Mat scores;
  cv::Point loc;
  double palace_s = 0, opencv_s = 0;
  long n = 0;
  std::size_t i = 0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const MatchCase& c = cases[i++ % cases.size()];
    const auto t0 = Clock::now();
    m.SetTemplate(c.tmpl_f.ptr<float>(), 21);
    benchmark::DoNotOptimize(m.Match(Aero1(), c.centre, 81, &peak));
    const auto t1 = Clock::now();
    MatchOpenCv(c, &scores, &loc);
    const auto t2 = Clock::now();
    palace_s += std::chrono::duration<double>(t1 - t0).count();
    opencv_s += std::chrono::duration<double>(t2 - t1).count();
    ++n;
  }
  state.counters["palace_us"] = 1e6 * palace_s / static_cast<double>(n);
  state.counters["opencv_us"] = 1e6 * opencv_s / static_cast<double>(n);
  state.counters["ratio"] = palace_s / opencv_s;
}
BENCHMARK(BM_MatchRatio)->Unit(benchmark::kMicrosecond);

void BM_TrackerUpdate(benchmark::State& state) {
  if (Aero1().empty()) return state.SkipWithError("cannot read aero1.jpg");
  const sequences::Sequence s = sequences::HoverJitter(Aero1(), 64, 3);
  auto tracker = FeatureTracker::Create(TrackerOptions{});
  if (!tracker || !tracker->Initialize(s.frames[0].grey, Eigen::Vector2d(160, 120)))
    return state.SkipWithError("initialise");
  (void)tracker->Update(s.frames[1].grey);
  std::size_t k = 2;
  long frames = 0;
  palace::tools::StartCountingAllocations();
  for (auto _ : state) {
    auto r = tracker->Update(s.frames[k].grey);
    benchmark::DoNotOptimize(r);
    k = k + 1 < s.frames.size() ? k + 1 : 1;
    ++frames;
  }
  const long allocs = palace::tools::StopCountingAllocations();
  state.counters["allocs"] = static_cast<double>(allocs) / static_cast<double>(frames);
  state.counters["supports"] = tracker->last().supports_active;
}
BENCHMARK(BM_TrackerUpdate)->Unit(benchmark::kMicrosecond);

// --real-images: the table on stdout and the JSON report, a row per sequence and tracker.
struct RealImagesReport {
  nlohmann::json rows = nlohmann::json::array();
  void Add(const std::string& seq_name, const std::string& who, const sequences::RunStats& st) {
    std::printf("%-14s %-18s %10.2f %10.2f %8d%s\n", seq_name.c_str(), who.c_str(),
                st.mean_error_px, st.final_error_px, st.frames,
                st.error.empty() ? "" : ("  " + st.error).c_str());
    rows.push_back({{"sequence", seq_name},
                    {"tracker", who},
                    {"mean_error_px", st.mean_error_px},
                    {"final_error_px", st.final_error_px},
                    {"max_error_px", st.max_error_px},
                    {"frames", st.frames},
                    {"error", st.error}});
  }
};

// The synthetic warps of aero1, three features each: palace and the thesis's OpenCV tracker,
// their errors averaged over the features.
void TrackSyntheticSequences(const cv::Mat& base, RealImagesReport* report) {
  const Eigen::Vector2d requests[] = {{185, 135}, {140, 105}, {175, 100}};
  const std::vector<sequences::Sequence> seqs = {
      sequences::HoverJitter(base, 300, 1), sequences::Zoom(base, 40), sequences::Yaw(base, 31),
      sequences::HoverJitter(base, 100, 2, /*brightness=*/true)};
  for (const sequences::Sequence& s : seqs) {
    sequences::RunStats palace_mean, opencv_mean;
    for (const Eigen::Vector2d& req : requests) {
      // Hover and brightness: no prediction (none is needed); zoom and yaw: the prediction.
      const bool predict = s.name == "4x zoom" || s.name == "30 deg yaw";
      const sequences::RunStats p = sequences::RunPalace(s, TrackerOptions{}, req, predict);
      const sequences::RunStats o = sequences::RunOpenCvReplace(s, 21, 81, p.start_px);
      for (auto [acc, st] : {std::pair{&palace_mean, &p}, std::pair{&opencv_mean, &o}}) {
        acc->mean_error_px += st->mean_error_px / std::size(requests);
        acc->final_error_px += st->final_error_px / std::size(requests);
        acc->frames = st->frames;
        if (!st->error.empty()) acc->error = st->error;
      }
    }
    report->Add(s.name, "palace hybrid", palace_mean);
    report->Add(s.name, "opencv replace", opencv_mean);
  }
}

// The graffiti pair's errors, palace's and OpenCV's, over the points tracked.
struct GraffitiScores {
  sequences::RunStats palace, opencv;
  int palace_within_1px = 0, opencv_within_1px = 0;
};

// Each point of a grid over graf1 once into graf3, its homography H as the prediction (palace
// warps its template by the local affine; OpenCV's template is graf1's, searched round the same
// prediction). "final" is the median over the points.
GraffitiScores TrackGraffitiPoints(const cv::Mat& g1, const cv::Mat& g3, const Eigen::Matrix3d& H) {
  TrackPrediction prediction;
  prediction.H_cur_from_prev = H;
  GraffitiScores scores;
  sequences::RunStats &gp = scores.palace, &go = scores.opencv;
  std::vector<double> errors_p, errors_o;
  for (int y = 100; y <= 540; y += 110) {
    for (int x = 150; x <= 650; x += 125) {
      auto t = FeatureTracker::Create(TrackerOptions{});
      if (!t || !t->Initialize(g1, Eigen::Vector2d(x, y))) continue;
      const Eigen::Vector2d p0 = t->initial_px();
      const Eigen::Vector2d truth = (H * p0.homogeneous()).hnormalized();
      if (truth.x() < 40 || truth.y() < 40 || truth.x() > g3.cols - 41 || truth.y() > g3.rows - 41)
        continue;
      auto r = t->Update(g3, &prediction);
      if (!r) continue;
      const double ep = (r->pixel - truth).norm();
      const cv::Mat tmpl =
          g1(cv::Rect(static_cast<int>(p0.x()) - 10, static_cast<int>(p0.y()) - 10, 21, 21));
      const cv::Rect window(static_cast<int>(std::lround(truth.x())) - 40,
                            static_cast<int>(std::lround(truth.y())) - 40, 81, 81);
      cv::Mat ncc;
      cv::matchTemplate(g3(window), tmpl, ncc, cv::TM_CCOEFF_NORMED);
      cv::Point loc;
      cv::minMaxLoc(ncc, nullptr, nullptr, nullptr, &loc);
      const double eo =
          (Eigen::Vector2d(window.x + loc.x + 10, window.y + loc.y + 10) - truth).norm();
      sequences::AddError(&gp, ep);
      sequences::AddError(&go, eo);
      errors_p.push_back(ep);
      errors_o.push_back(eo);
      scores.palace_within_1px += ep <= 1 ? 1 : 0;
      scores.opencv_within_1px += eo <= 1 ? 1 : 0;
    }
  }
  gp.mean_error_px /= std::max(1, gp.frames);
  go.mean_error_px /= std::max(1, go.frames);
  for (auto [st, e] : {std::pair{&gp, &errors_p}, std::pair{&go, &errors_o}}) {
    std::sort(e->begin(), e->end());
    st->final_error_px = e->empty() ? 0 : (*e)[e->size() / 2];
  }
  return scores;
}

// Graffiti 1 → 3 with its homography.
int TrackGraffiti(RealImagesReport* report) {
  const cv::Mat g1 = cv::imread(std::string(kGraf) + "graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat g3 = cv::imread(std::string(kGraf) + "graf3.png", cv::IMREAD_GRAYSCALE);
  cv::FileStorage fs(std::string(kGraf) + "H1to3p.xml", cv::FileStorage::READ);
  cv::Mat h;
  if (fs.isOpened()) fs["H13"] >> h;
  if (g1.empty() || g3.empty() || h.rows != 3)
    return palace::tools::Fail(std::string("cannot read the graffiti pair under ") + kGraf);
  Eigen::Matrix3d H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      H(i, j) = h.at<double>(i, j);
  const GraffitiScores scores = TrackGraffitiPoints(g1, g3, H);
  report->Add("graffiti 1->3", "palace hybrid", scores.palace);
  report->Add("graffiti 1->3", "opencv one match", scores.opencv);
  std::printf("graffiti 1->3: within 1 px: palace %d / %d, opencv %d / %d\n",
              scores.palace_within_1px, scores.palace.frames, scores.opencv_within_1px,
              scores.opencv.frames);
  report->rows.push_back({{"sequence", "graffiti 1->3"},
                          {"points", scores.palace.frames},
                          {"palace_within_1px", scores.palace_within_1px},
                          {"opencv_within_1px", scores.opencv_within_1px}});
  return palace::tools::kExitOk;
}

// --real-images
int RealImages(const std::string& json_path) {
  const cv::Mat& base = Aero1();
  if (base.empty()) return palace::tools::Fail(std::string("cannot read ") + kAero1);
  RealImagesReport report;
  std::printf("%-14s %-18s %10s %10s %8s\n", "sequence", "tracker", "mean px", "final px",
              "frames");
  TrackSyntheticSequences(base, &report);
  if (const int code = TrackGraffiti(&report); code != palace::tools::kExitOk) return code;
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << report.rows.dump(2) << "\n";
    if (!out) return palace::tools::Fail("cannot write " + json_path);
  } else {
    std::cout << report.rows.dump() << "\n";
  }
  return 0;
}

constexpr const char* kRealImagesUsage =
    "usage: palace_bench_track --real-images [--json FILE]\n"
    "  the tracking errors of palace and of the thesis's tracker with OpenCV on synthetic warps\n"
    "  of aero1.jpg and on the graffiti pair 1 -> 3: a table, and JSON (to FILE, or stdout)\n"
    "palace_bench_track [--benchmark_* options]: the speed benchmarks (--help lists them)\n";

int Run(int argc, char** argv) {
  cv::setNumThreads(1);
  const bool real_images = std::any_of(
      argv + 1, argv + argc, [](const char* a) { return std::string(a) == "--real-images"; });
  if (!real_images) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  }
  auto tool_args =
      palace::tools::ParseToolArgs(argc, argv, kRealImagesUsage, {"json"}, {"help", "real-images"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  return RealImages(tool_args.args.Get("json"));
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_bench_track", argc, argv, Run);
}
