// palace_slad: safe landing area determination on one range map (thesis §2.1.3). See kUsage.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "cv_pfm.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/io/image_file.hpp"
#include "palace/slad/map_images.hpp"
#include "palace/slad/range_noise_estimate.hpp"
#include "palace/slad/slad.hpp"
#include "palace/stereo/range_map.hpp"

namespace {

using namespace palace;
using tools::Fail;
using namespace palace::slad;
using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: palace_slad --range range.pfm|range.ply --model left.cahvor
                   --attitude ROLL,PITCH,YAW --camera-pitch DEG -o DIR

Safe landing area determination: the range map, turned level by the attitude, resampled onto
an N x N elevation grid; slope, roughness, distance-to-hazard and cost maps (eqs. 2.4-2.5);
the lowest-cost site whose whole footprint passes the constraints, or "no safe site".

  --range F           range.pfm (metres along each pixel's ray through --model, NaN = none:
                      palace_stereo or palace_render output) or range.ply (points in the rig
                      frame, as palace_stereo writes); or a comma list of range.pfm files of
                      frames taken hovering at one pose: averaged (a pixel every frame ranged),
                      and the noise model counts them
  --model F           the left camera model of the range map (palace_stereo: left_rect.cahvor;
                      palace_render: left.cahvor), rig frame
  --attitude R,P,Y    helicopter roll, pitch, yaw in degrees (eq. 2.11)
  --camera-pitch DEG  camera pitch offset theta_c, negative pointing down (eq. 2.9)
  --image F           the left image to mark with an X (default: left_rect.png or left.png
                      beside the range file, if there)
  --grid N            elevation grid cells per side, 16..2048 (default 400)
  --lander-base M     footprint diameter (default 3.0)
  --max-slope DEG     (default 15)      --max-roughness M   (default 0.15)
  --fixed-roughness   use --max-roughness at every range (the thesis); default: the limit
                      rises with the stereo range noise at long range
  --roughness-ceiling M   the highest the rising limit may go (default 0.3); ground whose
                      noise would need more is not judged (hazard): "descend"
  --baseline M --focal PX --disparity-sigma PX
                      the stereo noise model (defaults: 1.0 m, the model's focal length,
                      0.1 px)
  --stereo-stats F    palace_stereo's stats.json (a comma list, one per --range frame; or
                      "none"): its disparity_sigma_px, the frame's expected disparity error from
                      its images' noise and texture, raises --disparity-sigma where larger (the
                      mean over frames). Default: stats.json beside each range file, if there;
                      else the disparity noise estimated from the range map itself (residuals
                      of planes over 9x9-pixel blocks, their lower quartile); "none": only
                      --disparity-sigma
  --scale N           pixels per cell in the map PNGs (default 1)
  -o, --output DIR    output folder (created)
  -h, --help
  --version

writes: site.json (found, pixel [u, v], point [north, east, down] in the gravity-aligned frame
at the camera, metres, confidence, reason when none, the limits in force, frames averaged);
elevation.png, slope.png, roughness.png, safe_distance.png, cost.png, safe_landing.png
(Fig. 2.7, site circled), slad_maps.png (the six together), left_site.png (the image with the
X, Fig. 2.6) when an image is found; site.json's roughness_limit_m is the limit over the site's
footprint, or for no site the median over the judged ground (null if none was judged); its
disparity_sigma_px is the noise model's sigma in force and noise_source where the measured part
came from (stereo_stats, range_map or calibrated), with range_map_disparity_sigma_px when
estimated; elevation.pfm, slope_deg.pfm,
roughness.pfm, distance.pfm, cost.pfm for scripts.
Exit status: 0 success (a site or an honest "no safe site"), 1 bad input or failure, 2 bad
command line.
)";

// A PLY's points back onto the model's pixel lattice (each on the pixel it projects to; the
// nearest wins a shared pixel).
Expected<cv::Mat> LatticeFromPly(const std::string& path, const camera::CahvorModel& model) {
  auto points = stereo::ReadPlyPoints(path);
  if (!points) return points.error();
  const int W = model.size().width_px, H = model.size().height_px;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat lattice(H, W, CV_32FC3, cv::Scalar(nan, nan, nan));
  cv::Mat best(H, W, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  for (const Eigen::Vector3f& p : *points) {
    Eigen::Vector2d q;
    if (!p.allFinite() || !model.Project(p.cast<double>(), &q)) continue;
    const int x = static_cast<int>(std::lround(q.x())), y = static_cast<int>(std::lround(q.y()));
    if (x < 0 || y < 0 || x >= W || y >= H) continue;
    const float r = (p - model.C().cast<float>()).norm();
    if (r < best.at<float>(y, x)) {
      best.at<float>(y, x) = r;
      lattice.at<cv::Vec3f>(y, x) = cv::Vec3f(p.x(), p.y(), p.z());
    }
  }
  return lattice;
}

// The stereo's own disparity-error estimate for the frames (the mean of their stats.json's
// disparity_sigma_px), NaN when there is none. spec: --stereo-stats (empty: stats.json beside
// each range file where there, and none unless every frame has one with the key; "none": not
// read). A file given but unreadable or without the key is an error; so is a list whose length
// is not the frames'.
Expected<double> MeasuredDisparitySigma(const std::string& spec,
                                        const std::vector<std::string>& range_paths) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  if (spec == "none") return none;
  std::vector<std::string> files;
  if (spec.empty()) {
    for (const std::string& range : range_paths) {
      const fs::path beside = fs::path(range).parent_path() / "stats.json";
      if (fs::exists(beside)) files.push_back(beside.string());
    }
    if (files.size() != range_paths.size()) return none;  // not palace_stereo's output
  } else {
    files = tools::SplitList(spec);
    if (files.size() != range_paths.size())
      return MakeError(ErrorCode::kInvalidArgument,
                       "--stereo-stats: " + std::to_string(files.size()) + " files for " +
                           std::to_string(range_paths.size()) + " range frames");
  }
  const bool given = !spec.empty();
  double sum = 0;
  for (const std::string& file : files) {
    if (fs::is_directory(file))
      return MakeError(ErrorCode::kParseError, file + ": is a directory, not a stats.json");
    std::ifstream in(file);
    const json stats = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!in || stats.is_discarded() || !stats.is_object())
      return MakeError(
          fs::exists(file) ? ErrorCode::kParseError : ErrorCode::kNotFound,
          file + (fs::exists(file) ? ": not a readable stats.json" : ": no such file"));
    const auto it = stats.find("disparity_sigma_px");
    if (it == stats.end() && !given) return none;  // e.g. palace_stereo --refine-window 0
    if (it == stats.end() || !it->is_number() || !(it->get<double>() > 0))
      return MakeError(ErrorCode::kParseError,
                       file +
                           ": no disparity_sigma_px (palace_stereo with its refinement on "
                           "writes it)");
    sum += it->get<double>();
  }
  return sum / static_cast<double>(files.size());
}

// The checked command line: the model, the options and the range frames.
struct SladCommand {
  std::vector<double> attitude_deg;
  double camera_pitch_deg = 0, max_slope_deg = 0, scale = 1;
  camera::CahvorModel model;
  SladOptions options;
  std::string range_path;                // --range as given
  std::vector<std::string> range_paths;  // its frames
  double measured_sigma_px = 0;          // the stereo's own estimate; NaN when none
  // No stereo estimate and --stereo-stats not "none": the noise is estimated from the range map
  // itself (EstimateDisparityNoise).
  bool estimate_noise = false;
};

// Where the noise model's measured σ_d came from, for site.json.
struct NoiseUsed {
  std::string source = "calibrated";  // "stereo_stats", "range_map" or "calibrated"
  double range_map_sigma_px = std::numeric_limits<double>::quiet_NaN();
  int range_map_blocks = 0;
};

// Everything up to the model and the stereo's disparity-error estimate, in the order the
// errors are reported.
int ParseSladCommand(const tools::CliArgs& args, SladCommand* c) {
  for (const char* required : {"range", "model", "attitude", "camera-pitch", "output"})
    if (!args.Has(required)) return Fail(std::string("--") + required + " is required", 2);
  PALACE_TOOL_ASSIGN_OR_FAIL(c->attitude_deg, args.Numbers("attitude", 3), tools::kExitUsage);
  for (const double deg : c->attitude_deg)
    if (std::abs(deg) > 360)
      return Fail("--attitude: roll, pitch and yaw are degrees within ±360, got '" +
                      args.Get("attitude") + "'",
                  2);
  auto pitch = args.Number("camera-pitch", 0, -90, 90);
  auto grid = args.Number("grid", 400, 16, 2048);
  auto base = args.Number("lander-base", 3.0, 0.2, 30);
  auto slope = args.Number("max-slope", 15, 0.1, 75);
  auto rough = args.Number("max-roughness", 0.15, 1e-3, 10);
  auto ceiling = args.Number("roughness-ceiling", 0.3, 1e-3, 10);
  auto baseline = args.Number("baseline", 1.0, 1e-3, 100);
  auto focal = args.Number("focal", 0, 0, 1e6);
  auto sigma = args.Number("disparity-sigma", 0.1, 0, 10);
  auto scale = args.Number("scale", 1, 1, 16);
  for (const auto* e :
       {&pitch, &grid, &base, &slope, &rough, &ceiling, &baseline, &focal, &sigma, &scale})
    if (!*e) return Fail(e->error().message, 2);
  if (std::round(*grid) != *grid) return Fail("--grid must be a whole number", 2);
  c->camera_pitch_deg = *pitch;
  c->max_slope_deg = *slope;
  c->scale = *scale;

  PALACE_TOOL_ASSIGN_OR_FAIL(c->model, camera::ReadCahvorModel(args.Get("model")),
                             tools::kExitFailure);
  SladOptions& options = c->options;
  options.elevation.grid_cells = static_cast<int>(*grid);
  options.lander_base_m = *base;
  options.max_slope_rad = DegToRad(*slope);
  options.max_roughness_m = *rough;
  options.dynamic_roughness = !args.Has("fixed-roughness");
  options.max_roughness_limit_m = std::max(*ceiling, *rough);
  options.noise.baseline_m = *baseline;
  options.noise.disparity_sigma_px = *sigma;
  const auto& A = c->model.A();
  options.noise.focal_px = *focal > 0 ? *focal : A.cross(c->model.H()).norm();
  c->range_path = args.Get("range");
  c->range_paths = tools::SplitList(c->range_path);
  if (c->range_paths.empty()) return Fail("--range: no range file given", 2);
  if (c->range_paths.size() > 16) return Fail("--range: at most 16 frames", 2);
  options.noise.frames = static_cast<int>(c->range_paths.size());
  auto measured = MeasuredDisparitySigma(args.Get("stereo-stats"), c->range_paths);
  // A wrong number of files is the command line's fault (2); a file that is not there or not
  // palace_stereo's stats is bad input (1).
  if (!measured)
    return Fail(measured.error().message,
                measured.error().code == ErrorCode::kInvalidArgument ? 2 : 1);
  c->measured_sigma_px = *measured;
  c->estimate_noise = !std::isfinite(*measured) && args.Get("stereo-stats") != "none";
  return tools::kExitOk;
}

// Without the stereo's estimate, the disparity noise of the range map itself (of the average,
// when frames were averaged: per frame, it is that over the noise model's frame factor) raises
// the calibrated σ_d where larger, as the stereo's would.
int EstimateNoiseFromRange(const SladCommand& c, const cv::Mat& range, Slad* slad,
                           NoiseUsed* noise) {
  cv::Mat rays;
  PALACE_TOOL_CHECK(UnitRays(c.model, &rays), tools::kExitFailure);
  if (rays.size() != range.size()) return tools::kExitOk;  // SLAD names the mismatch
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      const RangeNoiseEstimate estimate,
      EstimateDisparityNoise(range, rays, c.model.A(),
                             c.options.noise.focal_px * c.options.noise.baseline_m),
      tools::kExitFailure, c.range_path);
  noise->range_map_blocks = estimate.blocks;
  if (!std::isfinite(estimate.disparity_sigma_px)) return tools::kExitOk;  // too little data
  noise->source = "range_map";
  noise->range_map_sigma_px = estimate.disparity_sigma_px;
  const double per_frame = estimate.disparity_sigma_px / c.options.noise.FrameFactor();
  // Below a thousandth of a pixel (an exact rendered map) it cannot raise the calibration.
  if (per_frame >= 1e-3)
    PALACE_TOOL_CHECK(slad->SetMeasuredDisparitySigma(std::min(per_frame, 10.0)),
                      tools::kExitFailure);
  return tools::kExitOk;
}

// SLAD on the range frames (averaged when several), a PLY's points, or one range map;
// *range_size: the range map's (empty for a point cloud).
int FindSladSite(const SladCommand& c, const ViewGeometry& view, Slad* slad, SladTimes* times,
                 cv::Size* range_size, SladSite* site, NoiseUsed* noise) {
  const std::string ext = fs::path(c.range_paths[0]).extension().string();
  Expected<SladSite> found = SladSite{};
  if (c.range_paths.size() > 1) {
    std::vector<cv::Mat> ranges;
    for (const std::string& path : c.range_paths) {
      if (fs::path(path).extension() != ".pfm")
        return Fail("--range: a list of frames must be range.pfm files, got '" + path + "'", 2);
      PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat range, tools::ReadPfmImage(path),
                                 tools::kExitFailure);
      if (range.channels() != 1 || (!ranges.empty() && range.size() != ranges[0].size()))
        return Fail(path + ": not a one-channel range map of the first frame's size");
      ranges.push_back(range);
    }
    cv::Mat mean;
    PALACE_TOOL_CHECK(stereo::AverageRanges(ranges, &mean), tools::kExitFailure);
    *range_size = mean.size();
    if (c.estimate_noise)
      if (const int code = EstimateNoiseFromRange(c, mean, slad, noise); code != tools::kExitOk)
        return code;
    found = slad->Run(mean, c.model, view, times);
  } else if (ext == ".ply") {
    PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat lattice, LatticeFromPly(c.range_path, c.model),
                               tools::kExitFailure);
    found = slad->RunOnPoints(lattice, c.model, view, times);
  } else {
    PALACE_TOOL_ASSIGN_OR_FAIL(const cv::Mat range, tools::ReadPfmImage(c.range_path),
                               tools::kExitFailure);
    if (range.channels() != 1)
      return Fail(c.range_path + ": a range map has one channel, this has " +
                  std::to_string(range.channels()));
    *range_size = range.size();
    if (c.estimate_noise)
      if (const int code = EstimateNoiseFromRange(c, range, slad, noise); code != tools::kExitOk)
        return code;
    found = slad->Run(range, c.model, view, times);
  }
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(*site, std::move(found), tools::kExitFailure, c.range_path);
  return tools::kExitOk;
}

// The picture to mark, read and checked before anything is written: it must be the image the
// range map's pixels are in (the rectified left image palace_stereo writes beside it). Empty
// when there is none.
int ReadSiteImage(const tools::CliArgs& args, const SladCommand& c, const cv::Size& range_size,
                  cv::Mat* site_image) {
  fs::path image_path = args.Get("image");
  if (image_path.empty()) {
    for (const char* name : {"left_rect.png", "left.png"}) {
      const fs::path candidate = fs::path(c.range_path).parent_path() / name;
      if (fs::exists(candidate)) {
        image_path = candidate;
        break;
      }
    }
  }
  if (image_path.empty()) return tools::kExitOk;
  PALACE_TOOL_ASSIGN_OR_FAIL(*site_image,
                             io::ReadImage(image_path.string(), io::ImageColour::kColour),
                             tools::kExitFailure);
  const cv::Size expected =
      range_size.empty() ? cv::Size(c.model.size().width_px, c.model.size().height_px) : range_size;
  if (expected.width > 0 && site_image->size() != expected)
    return Fail(image_path.string() + ": " + std::to_string(site_image->cols) + "x" +
                std::to_string(site_image->rows) + ", but the range map's pixels are " +
                std::to_string(expected.width) + "x" + std::to_string(expected.height) +
                " (give the rectified left image, palace_stereo's left_rect.png)");
  return tools::kExitOk;
}

json SiteJson(const SladCommand& c, const Slad& slad, const SladSite& site, const SladTimes& times,
              const NoiseUsed& noise) {
  json j;
  j["found"] = site.found;
  j["palace_build"] = tools::BuildVersion();
  if (site.found) {
    j["pixel"] = {site.pixel.x(), site.pixel.y()};
    j["point"] = {site.point_level.x(), site.point_level.y(), site.point_level.z()};
    j["confidence"] = site.confidence;
    j["slope_deg"] = RadToDeg(site.slope_rad);
    j["roughness_m"] = site.roughness_m;
    j["clearance_m"] = site.clearance_m;
    j["cell"] = {site.row, site.col};
  } else {
    j["reason"] = site.reason;
    j["confidence"] = 0.0;
  }
  // No site: the median limit over the judged ground; null when none was judged.
  j["roughness_limit_m"] =
      std::isfinite(site.roughness_limit_m) ? json(site.roughness_limit_m) : json(nullptr);
  j["disparity_sigma_px"] = site.disparity_sigma_px;
  if (std::isfinite(c.measured_sigma_px)) j["measured_disparity_sigma_px"] = c.measured_sigma_px;
  j["noise_source"] =
      std::isfinite(c.measured_sigma_px) ? std::string("stereo_stats") : noise.source;
  if (std::isfinite(noise.range_map_sigma_px)) {
    j["range_map_disparity_sigma_px"] = noise.range_map_sigma_px;
    j["range_map_noise_blocks"] = noise.range_map_blocks;
  }
  j["frames"] = c.options.noise.frames;
  j["distance_margin_m"] = site.distance_margin_m;
  j["candidates_checked"] = site.candidates_checked;
  const ElevationMap& e = slad.elevation();
  if (!e.elevation_m.empty()) {
    j["grid"] = {{"cells", e.cells()},
                 {"cell_m", e.cell_m},
                 {"north_max_m", e.north_max_m},
                 {"east_min_m", e.east_min_m},
                 {"known_fraction", static_cast<double>(e.known_cells()) /
                                        (static_cast<double>(e.cells()) * e.cells())}};
  }
  j["limits"] = {{"lander_base_m", c.options.lander_base_m},
                 {"max_slope_deg", c.max_slope_deg},
                 {"max_roughness_m", c.options.max_roughness_m},
                 {"dynamic_roughness", c.options.dynamic_roughness},
                 {"roughness_ceiling_m", c.options.max_roughness_limit_m}};
  j["timing_ms"] = {{"points", times.points_ms},
                    {"elevation", times.elevation_ms},
                    {"hazard", times.hazard_ms},
                    {"select", times.select_ms},
                    {"total", times.total_ms}};
  return j;
}

// The map PNGs and, for scripts, the maps as PFMs (none when no elevation map was made).
int WriteSladMaps(const fs::path& out, const SladCommand& c, const Slad& slad,
                  const SladSite& site) {
  const ElevationMap& e = slad.elevation();
  if (e.elevation_m.empty() || slad.maps().cost.empty()) return tools::kExitOk;
  const HazardMaps& m = slad.maps();
  const SladMapImages images =
      RenderMapImages(e, m, site, c.options.lander_base_m, static_cast<int>(c.scale));
  const std::pair<const cv::Mat*, const char*> pngs[] = {
      {&images.elevation, "elevation.png"}, {&images.slope, "slope.png"},
      {&images.roughness, "roughness.png"}, {&images.safe_distance, "safe_distance.png"},
      {&images.cost, "cost.png"},           {&images.safe_landing, "safe_landing.png"},
      {&images.mosaic, "slad_maps.png"}};
  for (const auto& [image, name] : pngs)
    if (!cv::imwrite((out / name).string(), *image))
      return Fail((out / name).string() + ": cannot write");
  cv::Mat slope_deg = m.slope_rad * (180.0 / 3.14159265358979323846);
  const std::pair<const cv::Mat*, const char*> pfms[] = {{&e.elevation_m, "elevation.pfm"},
                                                         {&slope_deg, "slope_deg.pfm"},
                                                         {&m.roughness_m, "roughness.pfm"},
                                                         {&m.distance_m, "distance.pfm"},
                                                         {&m.cost, "cost.pfm"}};
  for (const auto& [image, name] : pfms)
    PALACE_TOOL_CHECK(tools::WritePfmImage((out / name).string(), *image), tools::kExitFailure);
  return tools::kExitOk;
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(
      argc, argv, kUsage,
      {"range", "model", "attitude", "camera-pitch", "image", "grid", "lander-base", "max-slope",
       "max-roughness", "roughness-ceiling", "baseline", "focal", "disparity-sigma", "stereo-stats",
       "scale", "output"},
      {"help", "fixed-roughness"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  SladCommand c;
  if (const int code = ParseSladCommand(args, &c); code != tools::kExitOk) return code;
  PALACE_TOOL_ASSIGN_OR_FAIL(auto slad, Slad::Create(c.options), tools::kExitUsage);
  PALACE_TOOL_CHECK(slad.SetMeasuredDisparitySigma(c.measured_sigma_px), tools::kExitUsage);
  ViewGeometry view;
  view.attitude = {DegToRad(c.attitude_deg[0]), DegToRad(c.attitude_deg[1]),
                   DegToRad(c.attitude_deg[2])};
  view.camera_pitch_rad = DegToRad(c.camera_pitch_deg);
  PALACE_TOOL_CHECK(ValidateViewGeometry(view), tools::kExitUsage);

  SladTimes times;
  cv::Size range_size;  // empty for a point cloud
  SladSite site;
  NoiseUsed noise;
  if (const int code = FindSladSite(c, view, &slad, &times, &range_size, &site, &noise);
      code != tools::kExitOk)
    return code;
  cv::Mat site_image;
  if (const int code = ReadSiteImage(args, c, range_size, &site_image); code != tools::kExitOk)
    return code;

  const fs::path out = args.Get("output");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Fail(out.string() + ": cannot create (" + ec.message() + ")");
  const json j = SiteJson(c, slad, site, times, noise);
  PALACE_TOOL_CHECK(tools::WriteJsonFile(out / "site.json", j), tools::kExitFailure);
  if (const int code = WriteSladMaps(out, c, slad, site); code != tools::kExitOk) return code;
  if (!site_image.empty()) {
    PALACE_TOOL_CHECK(
        io::WriteImage((out / "left_site.png").string(), MarkSiteOnImage(site_image, site)),
        tools::kExitFailure);
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

// Exceptions from the libraries underneath (OpenCV) become messages, not aborts.
int GuardedRun(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    return Fail(std::string("unexpected error: ") + e.what());
  }
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_slad", argc, argv, GuardedRun);
}
