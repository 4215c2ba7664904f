// palace_track: the feature tracker (thesis §2.2) on an image sequence, or tracker and monocular
// position estimator (§2.3) on a palace_render sequence against its truth. See kUsage and
// docs/tracking.md ("palace_track").
#include <glob.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/io/image_file.hpp"
#include "palace/track/feature_tracker.hpp"
#include "track/sequence_run.hpp"

namespace {

using namespace palace;
using tools::Fail;
using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: palace_track --images 'GLOB' --pixel U,V [options] -o DIR
       palace_track --sequence DIR [options] -o DIR

Track one ground feature through a sequence (thesis 2.2: NCC template match over a search
window, kept reference template, support points, coasting / lost / reacquired states).

--images 'GLOB'       the images, tracked in name order (quote the pattern); any format
                      palace reads, converted to grey; all of one size
  --pixel U,V         the feature in the first image, px ((0,0) the centre of the top-left
                      pixel); the tracker may choose the best texture within 15 px of it
--sequence DIR        a palace_render --trajectory --track-point output (frames/, frames.csv,
                      sequence.json, left.cahvor, right.cahvor): tracks from the first frame's
                      true pixel (track_u, track_v) with the attitude's rotation and the
                      descent's scale as prediction, and runs the monocular position estimate
                      (2.3) with the frames' attitude and laser; the landing point is placed
                      from the first frame's true position (GPS at site selection)
  --attitude-delay-s S  attitude samples arrive S seconds after their stamps (0..2, default 0;
                      thesis 3.4's 0.25 s)
  --attitude-rate HZ  the attitude stream: frames.csv's per-frame attitudes slerped between
                      frames to this rate, an AHRS stand-in (default 100; 0: the frames' only)
  --no-sync           use the newest attitude that has arrived instead of waiting for the one
                      at the exposure time (the original system's failure)
  --true-pixel        open loop: feed MPE the true pixel from frames.csv, no tracker
  --sheet-every N     contact sheet: every Nth frame (default: about 20 tiles)
tracker:
  --template N        template side, odd px (default 21)
  --search N          search window side, odd px (default 81)
  --policy P          replace|first|hybrid template policy (default hybrid)
other:
  -o, --output DIR    output folder (created)
  -q                  no progress on stderr
  -h, --help
  --version

writes: track.csv (frame,file,u,v,coherence,state; u, v empty when lost), stats.json (frames,
lost_frames, mean_ms, max_ms: the tracker's time per frame, images in memory, one thread);
--sequence adds mpe.csv (frame,t_s,north_m,east_m,down_m,height_m,latency_ms,status,flag and,
with truth, true_north_m,true_east_m,true_down_m,error_horizontal_m,error_down_m), the MPE
errors and tracker drift in stats.json, and contact_sheet.png (an X on every Nth frame).
Exit status: 0 success, 1 bad input or failure, 2 bad command line.
)";

std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", decimals, v);
  return b;
}

// The files a pattern names, in name order (byte order, whatever the locale).
Expected<std::vector<std::string>> GlobFiles(const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), GLOB_ERR, nullptr, &g);
  std::vector<std::string> files;
  for (std::size_t i = 0; rc == 0 && i < g.gl_pathc; ++i)
    files.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  if (rc != 0 && rc != GLOB_NOMATCH)
    return MakeError(ErrorCode::kIoError, "--images '" + pattern + "': cannot read the folder");
  if (files.empty())
    return MakeError(ErrorCode::kNotFound, "--images '" + pattern + "': no file matches");
  std::sort(files.begin(), files.end());
  return files;
}

struct Timing {
  int count = 0;
  double sum_ms = 0, max_ms = 0;
  void Add(double ms) {
    ++count;
    sum_ms += ms;
    max_ms = std::max(max_ms, ms);
  }
  double mean_ms() const { return count > 0 ? sum_ms / count : 0.0; }
};

Status CreateOutput(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    return MakeError(ErrorCode::kIoError, dir.string() + ": cannot create (" + ec.message() + ")");
  return Status::Ok();
}

// --images: everything read and tracked before anything is written, so a bad image leaves no
// output that looks like a result.
int RunImages(const tools::CliArgs& args, const track::TrackerOptions& options, bool quiet) {
  if (!args.Has("pixel")) return Fail("--images needs --pixel U,V", 2);
  PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> pixel, args.Numbers("pixel", 2),
                             tools::kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<std::string> files, GlobFiles(args.Get("images")),
                             tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto tracker, track::FeatureTracker::Create(options),
                             tools::kExitUsage);

  std::string csv = "frame,file,u,v,coherence,state\n";
  Timing timing;
  int lost = 0;
  cv::Size size;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string& file = files[i];
    PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat grey, io::ReadImage(file, io::ImageColour::kGrey),
                               tools::kExitFailure);
    std::string row = std::to_string(i) + "," + file + ",";
    if (i == 0) {
      size = grey.size();
      const Eigen::Vector2d q(pixel[0], pixel[1]);
      if (q.x() < -0.5 || q.y() < -0.5 || q.x() > size.width - 0.5 || q.y() > size.height - 0.5)
        return Fail("--pixel " + args.Get("pixel") + " is outside " + file + " (" +
                    std::to_string(size.width) + "x" + std::to_string(size.height) + ")");
      if (Status st = tracker.Initialize(grey, q); !st)
        return Fail(file + ": " + st.error().message);
      row += Num(tracker.initial_px().x(), 3) + "," + Num(tracker.initial_px().y(), 3) +
             ",1.0000,initial";
    } else {
      if (grey.size() != size)
        return Fail(file + ": " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                    ", but " + files.front() + " is " + std::to_string(size.width) + "x" +
                    std::to_string(size.height));
      const auto t0 = std::chrono::steady_clock::now();
      auto update = tracker.Update(grey);
      timing.Add(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const auto r, std::move(update), tools::kExitFailure,
                                         file);
      const bool is_lost = r.state == track::TrackState::kLost;
      lost += is_lost ? 1 : 0;
      row += (is_lost ? "," : Num(r.pixel.x(), 3) + "," + Num(r.pixel.y(), 3)) + "," +
             Num(r.coherence, 4) + "," + track::ToString(r.state);
    }
    csv += row + "\n";
    if (!quiet && files.size() >= 100 && (i + 1) % 25 == 0)
      std::fprintf(stderr, "\rpalace_track: frame %zu/%zu", i + 1, files.size());
  }
  if (!quiet && files.size() >= 100) std::fprintf(stderr, "\n");
  const json stats = {{"frames", files.size()},
                      {"lost_frames", lost},
                      {"mean_ms", timing.mean_ms()},
                      {"max_ms", timing.max_ms},
                      {"initial_px", {tracker.initial_px().x(), tracker.initial_px().y()}},
                      {"initial_eigenvalue", tracker.initial_eigenvalue()},
                      {"template_px", options.template_side_px},
                      {"search_px", options.search_side_px},
                      {"policy", track::ToString(options.policy)},
                      {"palace_build", tools::BuildVersion()}};
  const fs::path out = args.Get("output");
  PALACE_TOOL_CHECK(CreateOutput(out), tools::kExitFailure);
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"track.csv", csv},
                                   {"stats.json", stats.dump(2) + "\n"}})
    PALACE_TOOL_CHECK(tools::WriteTextFile(out / name, text), tools::kExitFailure);
  std::cout << stats.dump(2) << "\n";
  return 0;
}

json Rms(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  double s = 0;
  for (double x : v)
    s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}
json MaxOf(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  return *std::max_element(v.begin(), v.end());
}

// --sequence's options (exit 2 on a bad one).
int ParseSequenceRunOptions(const tools::CliArgs& args, const track::TrackerOptions& options,
                            bool quiet, tools::SequenceRunOptions* so) {
  so->dir = args.Get("sequence");
  auto delay = args.Number("attitude-delay-s", 0, 0, 2);
  auto every = args.Number("sheet-every", 0, 1, 100000);
  auto rate = args.Number("attitude-rate", 100, 0, 1000);
  for (const auto* e : {&delay, &every, &rate})
    if (!*e) return Fail(e->error().message, 2);
  if (*every != std::floor(*every)) return Fail("--sheet-every must be a whole number", 2);
  so->attitude_delay_s = *delay;
  so->attitude_rate_hz = *rate;
  so->synchronise = !args.Has("no-sync");
  so->true_pixel = args.Has("true-pixel");
  so->tracker = options;
  so->progress = !quiet;
  so->sheet_every = static_cast<int>(*every);
  return tools::kExitOk;
}

// A sequence run's rows of track.csv and mpe.csv, and the figures stats.json sums up.
struct SequenceTally {
  std::string track_csv = "frame,file,u,v,coherence,state\n";
  std::string mpe_csv;
  bool truth = false;  // the frames have true positions
  Timing timing;
  int lost = 0, coasting = 0, reacquired = 0, valid = 0;
  std::vector<double> horizontal, down, drift, latency;
  double max_step_m = 0;
  double final_drift = std::nan("");
};

SequenceTally TallySequence(const tools::SequenceRun& run, bool true_pixel) {
  SequenceTally t;
  t.truth = !run.frames.empty() && run.frames.front().row.has_true_position();
  t.mpe_csv = "frame,t_s,north_m,east_m,down_m,height_m,latency_ms,status,flag";
  if (t.truth) t.mpe_csv += ",true_north_m,true_east_m,true_down_m,error_horizontal_m,error_down_m";
  t.mpe_csv += "\n";
  bool have_e0 = false, have_previous = false;
  Eigen::Vector2d e0(0, 0), previous_error(0, 0);
  for (const tools::SequenceFrame& f : run.frames) {
    if (f.timed) t.timing.Add(f.track_ms);
    t.lost += f.state == "lost" ? 1 : 0;
    t.coasting += f.state == "coasting" ? 1 : 0;
    t.reacquired += f.state == "reacquired" ? 1 : 0;
    t.track_csv += std::to_string(f.row.frame) + "," + f.file + "," +
                   (f.has_pixel ? Num(f.pixel.x(), 3) + "," + Num(f.pixel.y(), 3) : ",") + "," +
                   (true_pixel ? "" : Num(f.coherence, 4)) + "," + f.state + "\n";
    // Drift: the tracking error's change since the first frame (the tracker starts on the
    // true pixel rounded to a whole pixel, its fixed offset is not drift).
    if (f.has_pixel && f.row.has_true_pixel()) {
      const Eigen::Vector2d e = f.pixel - f.row.track_true_px;
      if (!have_e0) {
        e0 = e;
        have_e0 = true;
      }
      t.final_drift = (e - e0).norm();
      t.drift.push_back(t.final_drift);
    }
    const mpe::MpeEstimate& est = f.estimate;
    const Eigen::Vector3d p =
        est.valid ? est.p_inertial_m : Eigen::Vector3d::Constant(std::nan(""));
    t.mpe_csv += std::to_string(f.row.frame) + "," + Num(f.row.t_s, 4) + "," + Num(p.x(), 4) + "," +
                 Num(p.y(), 4) + "," + Num(p.z(), 4) + "," +
                 Num(est.valid ? est.height_m : std::nan(""), 4) + "," +
                 Num(est.valid ? UsToSeconds(est.latency_us) * 1e3 : std::nan(""), 1) + "," +
                 f.status + "," + f.flag;
    if (t.truth) {
      const Eigen::Vector3d& truth_ned = f.row.p_true_ned_m;
      const Eigen::Vector3d e = p - truth_ned;
      t.mpe_csv += "," + Num(truth_ned.x(), 4) + "," + Num(truth_ned.y(), 4) + "," +
                   Num(truth_ned.z(), 4) + "," + Num(e.head<2>().norm(), 4) + "," + Num(e.z(), 4);
      if (est.valid) {
        t.horizontal.push_back(e.head<2>().norm());
        t.down.push_back(std::abs(e.z()));
        if (have_previous)
          t.max_step_m = std::max(t.max_step_m, (e.head<2>() - previous_error).norm());
        previous_error = e.head<2>();
        have_previous = true;
      }
    }
    if (est.valid) {
      ++t.valid;
      t.latency.push_back(UsToSeconds(est.latency_us) * 1e3);
    }
    t.mpe_csv += "\n";
  }
  return t;
}

json SequenceStatsJson(const tools::SequenceRunOptions& so, const track::TrackerOptions& options,
                       const tools::SequenceRun& run, const SequenceTally& t) {
  return {
      {"frames", run.frames.size()},
      {"lost_frames", t.lost},
      {"coasting_frames", t.coasting},
      {"reacquired_frames", t.reacquired},
      {"mean_ms", t.timing.mean_ms()},
      {"max_ms", t.timing.max_ms},
      {"sequence", so.dir.string()},
      {"attitude_delay_s", so.attitude_delay_s},
      {"synchronise", so.synchronise},
      {"true_pixel", so.true_pixel},
      {"attitude_rate_hz", so.attitude_rate_hz},
      {"attitude_samples", run.attitude_samples},
      {"landing_point_frame", run.landing_point_frame},
      {"template_px", options.template_side_px},
      {"search_px", options.search_side_px},
      {"policy", track::ToString(options.policy)},
      {"mpe",
       {{"valid_frames", t.valid},
        {"invalid_frames", static_cast<int>(run.frames.size()) - t.valid},
        {"rms_horizontal_m", Rms(t.horizontal)},
        {"max_horizontal_m", MaxOf(t.horizontal)},
        {"final_horizontal_m", t.horizontal.empty() ? json(nullptr) : json(t.horizontal.back())},
        {"rms_down_m", Rms(t.down)},
        {"max_down_m", MaxOf(t.down)},
        {"max_error_step_m", t.truth ? json(t.max_step_m) : json(nullptr)},
        {"mean_latency_ms", t.latency.empty()
                                ? json(nullptr)
                                : json(std::accumulate(t.latency.begin(), t.latency.end(), 0.0) /
                                       static_cast<double>(t.latency.size()))},
        {"max_latency_ms", MaxOf(t.latency)}}},
      {"drift",
       {{"final_px", std::isfinite(t.final_drift) ? json(t.final_drift) : json(nullptr)},
        {"max_px", MaxOf(t.drift)},
        {"rms_px", Rms(t.drift)},
        {"frames_with_truth", t.drift.size()}}},
      {"palace_build", tools::BuildVersion()}};
}

int RunSequenceMode(const tools::CliArgs& args, const track::TrackerOptions& options, bool quiet) {
  tools::SequenceRunOptions so;
  if (const int code = ParseSequenceRunOptions(args, options, quiet, &so); code != tools::kExitOk)
    return code;
  PALACE_TOOL_ASSIGN_OR_FAIL(const tools::SequenceRun run, tools::RunSequence(so),
                             tools::kExitFailure);
  const SequenceTally tally = TallySequence(run, so.true_pixel);
  const json stats = SequenceStatsJson(so, options, run, tally);
  const fs::path out = args.Get("output");
  PALACE_TOOL_CHECK(CreateOutput(out), tools::kExitFailure);
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"track.csv", tally.track_csv},
        {"mpe.csv", tally.mpe_csv},
        {"stats.json", stats.dump(2) + "\n"}})
    PALACE_TOOL_CHECK(tools::WriteTextFile(out / name, text), tools::kExitFailure);
  if (!run.contact_sheet.empty())
    PALACE_TOOL_CHECK(io::WriteImage((out / "contact_sheet.png").string(), run.contact_sheet),
                      tools::kExitFailure);
  std::cout << stats.dump(2) << "\n";
  return 0;
}

Expected<track::TemplatePolicy> ParsePolicy(const std::string& name) {
  for (auto p : {track::TemplatePolicy::kReplace, track::TemplatePolicy::kFirst,
                 track::TemplatePolicy::kHybrid})
    if (name == track::ToString(p)) return p;
  return MakeError(ErrorCode::kInvalidArgument,
                   "--policy must be replace, first or hybrid, got '" + name + "'");
}

int Run(int argc, char** argv) {
  auto tool_args =
      tools::ParseToolArgs(argc, argv, kUsage,
                           {"images", "pixel", "sequence", "attitude-delay-s", "attitude-rate",
                            "sheet-every", "template", "search", "policy", "output"},
                           {"help", "quiet", "no-sync", "true-pixel"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  const bool quiet = args.Has("quiet");
  if (args.Has("images") == args.Has("sequence"))
    return Fail("give one of --images 'GLOB' and --sequence DIR", 2);
  if (!args.Has("output")) return Fail("an output folder is required (-o DIR)", 2);
  if (args.Has("images"))
    for (const char* s :
         {"attitude-delay-s", "attitude-rate", "no-sync", "true-pixel", "sheet-every"})
      if (args.Has(s)) return Fail(std::string("--") + s + " needs --sequence", 2);
  if (args.Has("sequence") && args.Has("pixel"))
    return Fail("--pixel is for --images (a sequence starts at its true pixel)", 2);

  track::TrackerOptions options;
  auto templ = args.Number("template", options.template_side_px, 3, 201);
  auto search = args.Number("search", options.search_side_px, 3, 801);
  for (const auto* e : {&templ, &search})
    if (!*e) return Fail(e->error().message, 2);
  for (const auto& [name, v] : {std::pair{"template", *templ}, std::pair{"search", *search}})
    if (v != std::floor(v) || static_cast<int>(v) % 2 == 0)
      return Fail(std::string("--") + name + " must be an odd whole number, got " + args.Get(name),
                  2);
  options.template_side_px = static_cast<int>(*templ);
  options.search_side_px = static_cast<int>(*search);
  if (args.Has("policy")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(options.policy, ParsePolicy(args.Get("policy")), tools::kExitUsage);
  }
  if (Status st = track::ValidateTrackerOptions(options); !st)
    return Fail("--template/--search: " + st.error().message, 2);
  return args.Has("images") ? RunImages(args, options, quiet)
                            : RunSequenceMode(args, options, quiet);
}

}  // namespace

int main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  return palace::tools::RunTool("palace_track", argc, argv, Run);
}
