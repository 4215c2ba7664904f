// palace_calibrate: stereo calibration from board images → CAHVOR models (thesis §2.1.1).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/calib/board_detector.hpp"
#include "palace/calib/calibration_checks.hpp"
#include "palace/calib/calibration_report.hpp"
#include "palace/calib/image_set.hpp"
#include "palace/calib/stereo_calibration.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/io/image_file.hpp"
#include "solver_logging.hpp"

namespace {

namespace fs = std::filesystem;
using namespace palace;
using tools::Fail;

constexpr const char* kUsage =
    R"(usage: palace_calibrate --board SPEC --left GLOB --right GLOB -o DIR [options]

Calibrates a stereo camera pair from images of a calibration board (thesis §2.1.1) and
writes CAHVOR models of both cameras in the rig frame (the left camera's frame).

required:
  --board SPEC        dots:COLSxROWS:SPACING_M[:DIAMETER_M]  dot grid (dark dots on light)
                      chess:COLSxROWS:SPACING_M             chessboard, inner corners
  --left GLOB         left images (quote the glob), e.g. 'calib/left*.png'
  --right GLOB        right images; paired with the left ones in sorted order
  -o, --output DIR    output folder (created)

options:
  --light-dots        the dots are lighter than the board
  --fit-optical-axis  also fit CAHVOR's O axis (alpha, beta); needs boards in every corner
  --no-r2             fit only the first radial term (R1)
  --min-views N       views with the board in both images needed (default 3)
  --outlier-sigmas K  drop observations beyond K robust sigmas (default 5)
  --threads N         solver threads (default: all cores)
  --max-rms PX        fail when the overall rms is above PX (default 2)
  -q, --quiet         no progress on stderr
  -h, --help          this text
  --version           the sources it was built from

outputs in DIR:
  left.cahvor, right.cahvor       CAHVOR models (JPL text), rig frame
  left.tsai.yaml, right.tsai.yaml the intermediate Tsai models (Table 2.1)
  report.json                     rms_px (overall, per camera, per image), outliers,
                                  baseline_m, focal lengths, principal points, 1-sigma
  residuals.png                   residual vectors of every observation

A result that is implausible for the images (rms above --max-rms; a focal length outside 0.1
to 20 image widths or fy/fx beyond 1/1.5..1.5; a principal point outside the image; a
baseline under 1 mm or over 25 board diagonals; optical axes over 45 deg apart) is a
failure: no model is written, report.json says why ("plausible": false, "implausible").
Every model written is read back with palace's own reader first.

exit status: 0 calibrated, 1 bad input or calibration failure, 2 bad command line.
)";

struct Args {
  std::string board, left, right, output;
  bool light_dots = false, quiet = false;
  calib::CalibrationOptions options;
  calib::PlausibilityLimits limits;
};

// The command line (cli_args.hpp), checked: each bad value is named, exit 2.
Expected<Args> ParseArgs(int argc, char** argv, bool* help) {
  auto parsed = tools::CliArgs::Parse(
      argc, argv,
      {"board", "left", "right", "output", "min-views", "threads", "max-rms", "outlier-sigmas"},
      {"help", "quiet", "light-dots", "fit-optical-axis", "no-r2"});
  if (!parsed) return parsed.error();
  const tools::CliArgs& cli = *parsed;
  *help = cli.Has("help");
  Args a;
  if (*help) return a;
  if (!cli.positional().empty())
    return Error{ErrorCode::kInvalidArgument,
                 "unknown argument '" + cli.positional()[0] + "' (see --help)"};
  a.board = cli.Get("board");
  a.left = cli.Get("left");
  a.right = cli.Get("right");
  a.output = cli.Get("output");
  a.light_dots = cli.Has("light-dots");
  a.quiet = cli.Has("quiet");
  a.options.fit_optical_axis = cli.Has("fit-optical-axis");
  if (cli.Has("no-r2")) a.options.fit_r2 = false;
  auto min_views = cli.Number("min-views", a.options.min_stereo_views, 1, 1e6);
  auto threads = cli.Number("threads", a.options.threads, 1, 1024);
  for (auto* v : {&min_views, &threads})
    if (!*v || **v != std::floor(**v))
      return Error{
          ErrorCode::kInvalidArgument,
          std::string(v == &min_views ? "--min-views" : "--threads") + " needs a positive integer"};
  a.options.min_stereo_views = static_cast<int>(*min_views);
  a.options.threads = static_cast<int>(*threads);
  if (cli.Has("max-rms")) {
    auto rms = cli.Number("max-rms", 0, 0, 1e9);
    if (!rms || !(*rms > 0))
      return Error{
          ErrorCode::kInvalidArgument,
          "--max-rms must be a positive number of pixels, got '" + cli.Get("max-rms") + "'"};
    a.limits.max_rms_px = *rms;
  }
  if (cli.Has("outlier-sigmas")) {
    auto k = cli.Number("outlier-sigmas", 0, -1e9, 1e9);
    if (!k || !(*k > 1)) return Error{ErrorCode::kInvalidArgument, "--outlier-sigmas must be > 1"};
    a.options.outlier_sigmas = *k;
  }
  return a;
}

// Every view's board detections, one view at a time so that memory does not grow with the
// number of images; a warning for each image without the board.
int DetectViews(const Args& a, const calib::BoardSpec& board, calib::StereoObservations* obs,
                std::vector<calib::ViewNotes>* notes) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto pairs, calib::FindStereoImagePairs(a.left, a.right),
                             tools::kExitFailure);
  obs->board = board;
  calib::DetectorOptions detector;
  detector.dark_dots = !a.light_dots;
  std::string size_source;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& [left_file, right_file] = pairs[i];
    PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat left,
                               calib::ReadCalibrationImage(left_file, &obs->size, &size_source),
                               tools::kExitFailure);
    PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat right,
                               calib::ReadCalibrationImage(right_file, &obs->size, &size_source),
                               tools::kExitFailure);
    calib::ViewNotes note;
    calib::StereoView view = calib::DetectStereoView(left, right, board, detector, &note);
    view.left_name = fs::path(left_file).filename().string();
    view.right_name = fs::path(right_file).filename().string();
    for (const auto& [file, text] :
         {std::pair{&left_file, &note.left_note}, std::pair{&right_file, &note.right_note}}) {
      if (!text->empty()) {
        std::cerr << "palace_calibrate: warning: " << *file << ": board not found, skipped ("
                  << *text << ")\n";
      }
    }
    if (!a.quiet) {
      std::fprintf(stderr, "[%zu/%zu] %s: %s, %s: %s\n", i + 1, pairs.size(),
                   view.left_name.c_str(), view.left_px ? "found" : "no board",
                   view.right_name.c_str(), view.right_px ? "found" : "no board");
    }
    obs->views.push_back(std::move(view));
    notes->push_back(std::move(note));
  }
  return tools::kExitOk;
}

// report.json and residuals.png, then (when the result is plausible) the models, each read back
// first.
int WriteOutputs(const Args& a, const calib::StereoCalibrationResult& result,
                 const calib::StereoObservations& obs, const std::vector<calib::ViewNotes>& notes) {
  std::error_code ec;
  fs::create_directories(a.output, ec);
  if (ec) return Fail("cannot create " + a.output + ": " + ec.message());
  const fs::path out(a.output);
  const std::vector<std::string> implausible = calib::ImplausibleCalibration(result, obs, a.limits);
  {
    // Written either way: when the result is refused, the report is how to see why.
    std::ofstream file(out / "report.json");
    file << calib::CalibrationReportJson(result, obs, notes, implausible);
    if (!file) return Fail("cannot write " + (out / "report.json").string());
  }
  PALACE_TOOL_CHECK(
      io::WriteImage((out / "residuals.png").string(), calib::DrawResidualVectors(result, obs)),
      tools::kExitFailure);
  if (!implausible.empty()) {
    std::string why;
    for (const std::string& r : implausible)
      why += "\n  " + r;
    return Fail("the calibration is implausible, no model written (" +
                (out / "report.json").string() + " has the details):" + why);
  }
  for (const auto& [model, name] :
       {std::pair{&result.left, "left.cahvor"}, std::pair{&result.right, "right.cahvor"}}) {
    PALACE_TOOL_CHECK(calib::WriteCheckedCameraModel(*model, (out / name).string()),
                      tools::kExitFailure);
  }
  for (const auto& [tsai, name] : {std::pair{&result.left_camera.tsai, "left.tsai.yaml"},
                                   std::pair{&result.right_camera.tsai, "right.tsai.yaml"}}) {
    PALACE_TOOL_CHECK(calib::WriteCheckedCameraModel(*tsai, (out / name).string()),
                      tools::kExitFailure);
  }
  return tools::kExitOk;
}

void PrintSummary(const Args& a, const calib::StereoCalibrationResult& result,
                  const calib::StereoObservations& obs) {
  const auto& L = result.left_camera;
  const auto& R = result.right_camera;
  std::printf("palace_calibrate: %zu views, board %s\n", obs.views.size(),
              calib::ToString(obs.board).c_str());
  std::printf("  rms              %.4f px  (left %.4f, right %.4f)\n", result.rms_px, L.rms_px,
              R.rms_px);
  std::printf("  left  fx fy      %.3f %.3f px   cx cy %.3f %.3f px   R1 R2 %.5f %.5f\n",
              L.intrinsics.fx_px, L.intrinsics.fy_px, L.intrinsics.cx_px, L.intrinsics.cy_px,
              L.intrinsics.r1, L.intrinsics.r2);
  std::printf("  right fx fy      %.3f %.3f px   cx cy %.3f %.3f px   R1 R2 %.5f %.5f\n",
              R.intrinsics.fx_px, R.intrinsics.fy_px, R.intrinsics.cx_px, R.intrinsics.cy_px,
              R.intrinsics.r1, R.intrinsics.r2);
  std::printf("  baseline         %.2f mm (1-sigma %.2f mm)\n", result.baseline_m * 1e3,
              result.baseline_sigma_m * 1e3);
  std::printf("  outliers dropped %d\n", result.outliers_dropped);
  std::printf("  wrote            %s/{left,right}.cahvor, report.json, residuals.png\n",
              a.output.c_str());
}

}  // namespace

int Main(int argc, char** argv) {
  palace::tools::QuietLibraryLogging(argv[0]);
  bool help = false;
  PALACE_TOOL_ASSIGN_OR_FAIL(const Args a, ParseArgs(argc, argv, &help), tools::kExitUsage);
  if (help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (a.board.empty() || a.left.empty() || a.right.empty() || a.output.empty()) {
    std::fputs(kUsage, stderr);
    return Fail("--board, --left, --right and -o are required", 2);
  }
  PALACE_TOOL_ASSIGN_OR_FAIL(const calib::BoardSpec board, calib::ParseBoardSpec(a.board),
                             tools::kExitUsage);
  calib::StereoObservations obs;
  std::vector<calib::ViewNotes> notes;
  if (const int code = DetectViews(a, board, &obs, &notes); code != tools::kExitOk) return code;
  if (!a.quiet) std::fprintf(stderr, "solving...\n");
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto result, calib::CalibrateStereo(obs, a.options),
                             tools::kExitFailure);
  if (const int code = WriteOutputs(a, result, obs, notes); code != tools::kExitOk) return code;
  PrintSummary(a, result, obs);
  return 0;
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_calibrate", argc, argv, Main);
}
