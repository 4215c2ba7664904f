// palace_stereo: stereo ranging on one image pair (thesis §2.1.2). See kUsage.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "cv_pfm.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/io/image_file.hpp"
#include "palace/stereo/disparity_pipeline.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace {

using namespace palace;
using tools::Fail;
using namespace palace::stereo;
using json = nlohmann::json;

constexpr const char* kUsage = R"(usage: palace_stereo --left L.png --right R.png
                     (--left-model L.cahvor --right-model R.cahvor | --rectified) -o DIR

Stereo ranging: pyramid reduction, prefilter, CAHVOR rectification, disparity by semi-global
census matching (or plain block matching, --mode block) and range map.

  --left-model F --right-model F   CAHVOR/CAHV models of the pair (rig frame)
  --rectified           the pair is already rectified (rows aligned, as Middlebury pairs):
                        no models, disparity only
  --max-disparity N     searched disparities 0..N-1, multiple of 16 (default 96)
  --mode sgm|block      semi-global matching (default) or plain block matching
  --cost census|sad     census of the raw images (default) or SAD of the prefiltered ones
  --window N            odd block size, 3..15 (default 5)
  --p1 N --p2 N         semi-global penalties (default: by cost, 2n^2 and 16n^2 for census)
  --paths 5|3           semi-global paths: 5 (default), or 3 without the diagonals
  --pyramid-level L     0, 1 or 2: halve the images L times first (default 0)
  --prefilter log|bilateral   (default log)
  --uniqueness PCT      (default 10)    --texture T   (default 2)
  --lr-max-diff PX      left-right check tolerance, -1 off (default 1)
  --refine-window N     sub-pixel refinement on the images: odd window 3..15, 0 off (default 9)
  --refine-max-sigma PX use it where its standard error is at most PX (default 0.1)
  --refine-max-sigma-far PX
                        and, where it moves the disparity more than half a pixel from the
                        matcher's, at most PX (default 0.05)
  --threads N           row bands prefiltered (bilateral), matched and refined in parallel
                        (default 1); the results are the same for every N (the matcher's
                        bands are fixed by the image: at most two)
  -o, --output DIR      output folder (created)
  -h, --help
  --version

writes: disparity.pfm (float32, rectified-left pixels, NaN where invalid), disparity.png
(colour, black = hole), and with models range.pfm (metres along each rectified-left pixel's
ray, NaN where invalid), range.ply (points in the rig frame, metres), left_rect.cahvor (the
rectified left model range.pfm pairs with; what palace_slad reads), right_rect.cahvor and
left_rect.png (the rectified left image, whose pixels disparity and range are in);
stats.json (density, ms per stage, total_ms = images in memory to disparity and range, in
the steady state: the pair is processed twice and the second call timed; first_call_ms is
the first, which also allocates; with the refinement on, disparity_sigma_px: the frame's
expected disparity error from its images' noise and texture, which palace_slad reads).
Exit status: 0 success, 1 bad input or failure, 2 bad command line.
)";

cv::Mat ColourDisparity(const cv::Mat& disparity, int max_disparity) {
  cv::Mat scaled;
  disparity.convertTo(scaled, CV_8U, 255.0 / max_disparity);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), disparity != disparity);  // NaN ≠ NaN: holes black
  return colour;
}

Status WriteFloat(const std::filesystem::path& path, const cv::Mat& m) {
  return tools::WritePfmImage(path.string(), m);
}

// The matcher's, prefilter's and refinement's options from the command line (exit 2 on a bad
// one); *mode and *cost as given, for stats.json.
int ParseStereoOptions(const tools::CliArgs& args, StereoOptions* options, std::string* mode,
                       std::string* cost) {
  auto max_d = args.Number("max-disparity", 96, 16, 256);
  auto window = args.Number("window", 5, 3, 15);
  auto p1 = args.Number("p1", 0, 0, 4000);
  auto p2 = args.Number("p2", 0, 0, 4000);
  auto paths = args.Number("paths", 5, 3, 5);
  auto level = args.Number("pyramid-level", 0, 0, 2);
  auto uniq = args.Number("uniqueness", 10, 0, 100);
  auto texture = args.Number("texture", 2, 0, 127);
  auto lr = args.Number("lr-max-diff", 1, -1, 64);
  auto threads = args.Number("threads", 1, 1, 64);
  auto refine_window = args.Number("refine-window", RefineOptions{}.window_px, 0, 15);
  auto refine_sigma = args.Number("refine-max-sigma", RefineOptions{}.max_sigma_px, 1e-3, 1);
  auto refine_far = args.Number("refine-max-sigma-far", RefineOptions{}.max_sigma_far_px, 1e-3, 1);
  for (const auto* e : {&max_d, &window, &p1, &p2, &paths, &level, &uniq, &texture, &lr, &threads,
                        &refine_window, &refine_sigma, &refine_far})
    if (!*e) return Fail(e->error().message, 2);
  options->match.max_disparity = static_cast<int>(*max_d);
  options->match.window_px = static_cast<int>(*window);
  options->match.uniqueness_pct = static_cast<int>(*uniq);
  options->match.texture_threshold = static_cast<int>(*texture);
  options->match.lr_max_diff_px = static_cast<int>(*lr);
  options->match.threads = static_cast<int>(*threads);
  options->refine.threads = options->match.threads;
  options->prefilter.threads = options->match.threads;
  options->match.p1 = static_cast<int>(*p1);
  options->match.p2 = static_cast<int>(*p2);
  options->match.paths = static_cast<int>(*paths);
  options->refine.window_px = static_cast<int>(*refine_window);
  options->refine.max_sigma_px = *refine_sigma;
  options->refine.max_sigma_far_px = *refine_far;
  *mode = args.Get("mode", "sgm");
  *cost = args.Get("cost", "census");
  if (*mode != "sgm" && *mode != "block")
    return Fail("--mode must be sgm or block, got '" + *mode + "'", 2);
  if (*cost != "census" && *cost != "sad")
    return Fail("--cost must be census or sad, got '" + *cost + "'", 2);
  options->match.mode = *mode == "sgm" ? MatchMode::kSemiGlobal : MatchMode::kBlock;
  options->match.cost = *cost == "census" ? MatchCost::kCensus : MatchCost::kSad;
  options->pyramid_level = static_cast<int>(*level);
  const std::string prefilter = args.Get("prefilter", "log");
  if (prefilter == "bilateral") {
    options->prefilter.kind = PrefilterKind::kBilateral;
  } else if (prefilter != "log") {
    return Fail("--prefilter must be log or bilateral, got '" + prefilter + "'", 2);
  }
  PALACE_TOOL_CHECK(ValidateMatchOptions(options->match), tools::kExitUsage);
  PALACE_TOOL_CHECK(ValidateRefineOptions(options->refine), tools::kExitUsage);
  return tools::kExitOk;
}

// --left and --right as 8-bit grey images of one size (colour ones converted).
int ReadStereoImages(const tools::CliArgs& args, cv::Mat* left, cv::Mat* right) {
  for (auto [image, name] : {std::pair{left, "left"}, std::pair{right, "right"}}) {
    const std::string path = args.Get(name);
    PALACE_TOOL_ASSIGN_OR_FAIL(*image, io::ReadImage(path), tools::kExitFailure);
    if (image->depth() != CV_8U) return Fail(path + ": must be an 8-bit image");
    if (image->channels() == 3) cv::cvtColor(*image, *image, cv::COLOR_BGR2GRAY);
    if (image->channels() != 1) return Fail(path + ": must be grey or colour");
  }
  if (left->size() != right->size())
    return Fail("the images differ in size: " + args.Get("left") + " is " +
                std::to_string(left->cols) + "x" + std::to_string(left->rows) + ", " +
                args.Get("right") + " " + std::to_string(right->cols) + "x" +
                std::to_string(right->rows));
  return tools::kExitOk;
}

// What one run of the matcher gives: the disparity, the refinement's figures, and stats.json's
// timing (and, with models, geometry) entries.
struct StereoRun {
  cv::Mat disparity;
  RefineStats refine;
  json stats;
};

// --rectified: disparity only, twice (the second call is the steady state a flight loop sees:
// buffers exist).
int MatchRectified(const StereoOptions& options, const cv::Mat& left, const cv::Mat& right,
                   StereoRun* run) {
  DisparityOptions d{options.prefilter, options.match, options.refine};
  PALACE_TOOL_ASSIGN_OR_FAIL(auto matcher, RectifiedDisparity::Create(d), tools::kExitUsage);
  StageTimes times;
  PALACE_TOOL_CHECK(matcher.Compute(left, right, &run->disparity, &times), tools::kExitFailure);
  run->stats["first_call_ms"] = times.total_ms;
  PALACE_TOOL_CHECK(matcher.Compute(left, right, &run->disparity, &times, &run->refine),
                    tools::kExitFailure);
  run->stats["timing_ms"] = {{"prefilter", times.prefilter_ms},
                             {"disparity", times.disparity_ms},
                             {"refine", times.refine_ms}};
  run->stats["total_ms"] = times.total_ms;
  return tools::kExitOk;
}

// With models: rectification, disparity and range, twice as MatchRectified; writes the
// rectified models, range.pfm, range.ply and left_rect.png.
int RangeWithModels(const tools::CliArgs& args, const StereoOptions& options, const cv::Mat& left,
                    const cv::Mat& right, const std::filesystem::path& out, StereoRun* run) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto lm, camera::ReadCahvorModel(args.Get("left-model")),
                             tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto rm, camera::ReadCahvorModel(args.Get("right-model")),
                             tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto pipeline, StereoPipeline::Create(lm, rm, options),
                             tools::kExitFailure);
  StereoResult result;
  PALACE_TOOL_CHECK(pipeline.Compute(left, right, &result), tools::kExitFailure);
  run->stats["first_call_ms"] = result.times.total_ms;
  PALACE_TOOL_CHECK(pipeline.Compute(left, right, &result), tools::kExitFailure);
  run->disparity = result.disparity;
  run->refine = result.refine;
  const auto& t = result.times;
  run->stats["timing_ms"] = {{"pyramid", t.pyramid_ms}, {"prefilter", t.prefilter_ms},
                             {"rectify", t.rectify_ms}, {"disparity", t.disparity_ms},
                             {"refine", t.refine_ms},   {"range", t.range_ms}};
  run->stats["total_ms"] = t.total_ms;
  const RectifiedPair& rp = pipeline.rectified();
  run->stats["focal_px"] = rp.focal_px;
  run->stats["baseline_m"] = rp.baseline_m;
  for (auto [model, name] :
       {std::pair{&rp.left, "left_rect.cahvor"}, std::pair{&rp.right, "right_rect.cahvor"}}) {
    PALACE_TOOL_CHECK(camera::WriteCameraModel(camera::CahvorModel(*model), (out / name).string()),
                      tools::kExitFailure);
  }
  PALACE_TOOL_CHECK(WriteFloat(out / "range.pfm", result.range.range_m), tools::kExitFailure);
  cv::Mat left_rect_grey;
  PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat reduced, PyramidReduce(left, options.pyramid_level),
                             tools::kExitFailure);
  PALACE_TOOL_CHECK(rp.left_table.Apply(reduced, &left_rect_grey), tools::kExitFailure);
  PALACE_TOOL_CHECK(WritePly((out / "range.ply").string(), result.range.point_m, left_rect_grey),
                    tools::kExitFailure);
  if (!cv::imwrite((out / "left_rect.png").string(), left_rect_grey))
    return Fail((out / "left_rect.png").string() + ": cannot write");
  return tools::kExitOk;
}

// stats.json's figures of the disparity and the options it was made with.
void AddDisparityStats(const StereoOptions& options, const std::string& mode,
                       const std::string& cost, StereoRun* run) {
  json& stats = run->stats;
  const cv::Mat& disparity = run->disparity;
  const RefineStats& refine = run->refine;
  std::size_t valid = 0;
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x)
      valid += std::isnan(disparity.at<float>(y, x)) ? 0 : 1;
  stats["density"] = static_cast<double>(valid) / static_cast<double>(disparity.total());
  stats["width"] = disparity.cols;
  stats["height"] = disparity.rows;
  stats["max_disparity"] = options.match.max_disparity;
  stats["pyramid_level"] = options.pyramid_level;
  stats["threads"] = options.match.threads;
  stats["mode"] = mode;
  stats["cost"] = cost;
  if (mode == "sgm") stats["paths"] = options.match.paths;
  stats["refine_window"] = options.refine.window_px;
  stats["palace_build"] = tools::BuildVersion();
  if (options.refine.window_px > 0) {
    stats["refine_max_sigma_px"] = options.refine.max_sigma_px;
    stats["refine_max_sigma_far_px"] = options.refine.max_sigma_far_px;
    if (refine.windows > 0)
      stats["refined_fraction"] =
          static_cast<double>(refine.refined) / static_cast<double>(disparity.total());
    // The frame's expected disparity error from its noise and texture (what palace_slad's
    // --stereo-stats reads), and what it is made of.
    if (std::isfinite(refine.disparity_sigma_px)) {
      stats["disparity_sigma_px"] = refine.disparity_sigma_px;
      stats["image_noise_dn"] = refine.image_noise_dn;
      stats["texture_gradient_dn"] = refine.texture_gradient_dn;
    }
  }
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(argc, argv, kUsage,
                                        {"left",
                                         "right",
                                         "left-model",
                                         "right-model",
                                         "max-disparity",
                                         "mode",
                                         "cost",
                                         "window",
                                         "p1",
                                         "p2",
                                         "paths",
                                         "pyramid-level",
                                         "prefilter",
                                         "uniqueness",
                                         "texture",
                                         "lr-max-diff",
                                         "threads",
                                         "refine-window",
                                         "refine-max-sigma",
                                         "refine-max-sigma-far",
                                         "output"},
                                        {"help", "rectified"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  if (!args.Has("left") || !args.Has("right")) return Fail("--left and --right are required", 2);
  if (!args.Has("output")) return Fail("an output folder is required (-o DIR)", 2);
  const bool rectified = args.Has("rectified");
  if (rectified == (args.Has("left-model") || args.Has("right-model")))
    return Fail("give --left-model and --right-model, or --rectified", 2);
  if (!rectified && !(args.Has("left-model") && args.Has("right-model")))
    return Fail("--left-model and --right-model go together", 2);
  StereoOptions options;
  std::string mode, cost;
  if (const int code = ParseStereoOptions(args, &options, &mode, &cost); code != tools::kExitOk)
    return code;
  cv::Mat left, right;
  if (const int code = ReadStereoImages(args, &left, &right); code != tools::kExitOk) return code;

  const std::filesystem::path out = args.Get("output");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return Fail(out.string() + ": cannot create (" + ec.message() + ")");
  StereoRun run;
  if (const int code = rectified ? MatchRectified(options, left, right, &run)
                                 : RangeWithModels(args, options, left, right, out, &run);
      code != tools::kExitOk)
    return code;
  AddDisparityStats(options, mode, cost, &run);
  PALACE_TOOL_CHECK(WriteFloat(out / "disparity.pfm", run.disparity), tools::kExitFailure);
  if (!cv::imwrite((out / "disparity.png").string(),
                   ColourDisparity(run.disparity, options.match.max_disparity)))
    return Fail((out / "disparity.png").string() + ": cannot write");
  PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "stats.json", run.stats), tools::kExitFailure);
  std::cout << run.stats.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  return palace::tools::RunTool("palace_stereo", argc, argv, Run);
}
