// palace_render: render the simulated world through the stereo rig, with its ground truth.
// See kUsage below and docs/simulator.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "cv_pfm.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/core/data_dir.hpp"
#include "palace/eval/truth_grid.hpp"
#include "palace/io/image_file.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/object_ids.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/trajectory.hpp"

namespace {

using namespace palace;
using tools::Fail;
using namespace palace::sim;
using json = nlohmann::json;

constexpr const char* kUsage = R"(usage: palace_render [options] -o DIR

Render the simulated world through the stereo rig (left and right CAHVOR cameras on a rod,
laser rangefinder on the left optical axis) and write the images with their ground truth.

where:
  --world FILE          world YAML (default: the bundled worlds/parking_lot.yaml of palace's
                        data folder: $PALACE_DATA_DIR, else <prefix>/share/palace)
  --pose N,E,D,ROLL,PITCH,YAW
                        helicopter body in the inertial NED frame: metres and degrees
                        (eq. 2.11); D < 0 is above the ground
  --view NAME           a viewpoint of the world file (default: its first one, when no
                        --pose or --trajectory is given)
  --trajectory CSV      render a sequence (t_s,north_m,east_m,down_m,roll_deg,pitch_deg,
                        yaw_deg; palace_trajectory writes them)
  --track-point N,E,D   sequences: the true left-image pixel of this world point per frame
  --frame-truth         sequences: also write each frame's range.pfm and object_id.png
camera rig:
  --camera-pitch DEG    θc of eq. 2.9, negative pointing down (default -60: 30 degrees from
                        vertical, thesis 4.1.3; or the viewpoint's)
  --left-model FILE --right-model FILE
                        CAHVOR/CAHV models in the rig frame (default: built-in 640x480 rig,
                        1 m baseline, fx 520 px, mild barrel distortion)
sensors:
  --lighting LEVEL      scene lighting 0..1, the thesis's 0-100 % (default: the world's)
  --exposure GAIN       image gain (default 1)
  --noise-sigma DN      Gaussian read noise in 8-bit levels (default 0)
  --seed N              seed of sensor noise and laser errors (default 1)
  --supersample N       grey samples per pixel and axis, 1, 2 or 3: anti-aliases geometric
                        edges (paint, outlines) as a real pixel integrates them (default 1;
                        2 takes about 2.4x the render time); truth stays exact
safe-landing truth:
  --lander-base M       footprint diameter (default 3.0)
  --max-slope DEG       (default 15)     --max-roughness M   (default 0.15)
  --truth-cell M        grid cell (default 0.1)
other:
  --gl-backend auto|egl|osmesa   (default auto; also PALACE_GL_BACKEND)
  --preview-scale F     size of preview.png relative to the two images side by side
                        (default 1)
  -o, --output DIR      output folder (created)
  -h, --help
  --version

single frame writes: left.png right.png (8-bit grey), range.pfm (left camera, metres along
each pixel's ray, NaN where sky), points.pfm (3 channels: x y z in the rig frame, metres),
object_id.png (16-bit object ids, 65535 sky; legend in truth.json), safe.png (left pixels:
255 safe to land centred there, 0 unsafe, 128 unknown), distance_to_hazard.pfm (left
pixels, metres), truth_grid_safe.png truth_grid_distance.pfm truth_grid_height.pfm (north-up
ground grid), left.cahvor right.cahvor (rig frame), truth.json, preview.png.
sequences write frames/NNNNNN_{left,right}.png, frames.csv, sequence.json and the models.
Exit status: 0 success, 1 bad input or failure, 2 bad command line.
)";

Status WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image))
    return MakeError(ErrorCode::kIoError, path.string() + ": cannot write");
  return Status::Ok();
}

Status WriteFloatMap(const std::filesystem::path& path, const cv::Mat& m) {
  return tools::WritePfmImage(path.string(), m);
}

json PoseJson(const VehiclePose& p) {
  return {{"position_ned_m", {p.p_inertial_m.x(), p.p_inertial_m.y(), p.p_inertial_m.z()}},
          {"roll_deg", RadToDeg(p.attitude.roll_rad)},
          {"pitch_deg", RadToDeg(p.attitude.pitch_rad)},
          {"yaw_deg", RadToDeg(p.attitude.yaw_rad)}};
}

json Vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

json OptionalNumber(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

// Range with NaN for sky (what palace_stereo and palace_slad read as "no data").
cv::Mat RangeWithNan(const cv::Mat& range_m) {
  cv::Mat out = range_m.clone();
  out.setTo(std::numeric_limits<float>::quiet_NaN(),
            range_m == std::numeric_limits<float>::infinity());
  return out;
}

// NED points → rig frame (the frame of left.cahvor): p_rig = T_rig_from_inertial p_ned.
cv::Mat PointsInRig(const cv::Mat& point_ned, const RigidTransform& T_rig_from_inertial) {
  cv::Mat out(point_ned.size(), CV_32FC3);
  for (int y = 0; y < point_ned.rows; ++y) {
    for (int x = 0; x < point_ned.cols; ++x) {
      const cv::Vec3f p = point_ned.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[0])) {
        out.at<cv::Vec3f>(y, x) = p;
        continue;
      }
      const Eigen::Vector3d q = T_rig_from_inertial * Eigen::Vector3d(p[0], p[1], p[2]);
      out.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                          static_cast<float>(q.z()));
    }
  }
  return out;
}

cv::Mat ObjectIdPng(const cv::Mat& object_id) {
  cv::Mat out(object_id.size(), CV_16UC1);
  for (int y = 0; y < object_id.rows; ++y)
    for (int x = 0; x < object_id.cols; ++x) {
      const int id = object_id.at<int>(y, x);
      out.at<unsigned short>(y, x) = static_cast<unsigned short>(id < 0 || id > 65534 ? 65535 : id);
    }
  return out;
}

json ObjectsInView(const World& world, const cv::Mat& object_id) {
  std::map<int, int> pixels;
  for (int y = 0; y < object_id.rows; ++y)
    for (int x = 0; x < object_id.cols; ++x)
      ++pixels[object_id.at<int>(y, x)];
  json list = json::array();
  for (const auto& [id, count] : pixels) {
    const ObjectRef ref = DescribeObject(world, id);
    list.push_back({{"id", id < 0 ? 65535 : id},
                    {"kind", id < 0 ? "sky" : ObjectKindName(ref.kind)},
                    {"index", ref.index},
                    {"pixels", count}});
  }
  return list;
}

// Left image tinted by the truth (green safe, red unsafe), the laser spot and the roomiest safe
// site marked, beside the right image.
cv::Mat Preview(const StereoFrame& frame, const cv::Mat& safe_u8,
                const std::optional<Eigen::Vector2d>& best_px) {
  cv::Mat left, right;
  cv::cvtColor(frame.left.grey_u8, left, cv::COLOR_GRAY2BGR);
  cv::cvtColor(frame.right.grey_u8, right, cv::COLOR_GRAY2BGR);
  for (int y = 0; y < left.rows; ++y) {
    for (int x = 0; x < left.cols; ++x) {
      const unsigned char s = safe_u8.empty() ? 128 : safe_u8.at<unsigned char>(y, x);
      if (s == 128) continue;
      cv::Vec3b& p = left.at<cv::Vec3b>(y, x);
      const cv::Vec3b tint = s ? cv::Vec3b(60, 200, 60) : cv::Vec3b(40, 40, 230);
      for (int c = 0; c < 3; ++c)
        p[c] = static_cast<unsigned char>((3 * p[c] + tint[c]) / 4);
    }
  }
  Eigen::Vector2d laser_px;
  if (frame.laser_true_m &&
      frame.rig.left.Project(
          frame.rig.laser_origin_ned_m + *frame.laser_true_m * frame.rig.laser_direction_ned,
          &laser_px)) {
    cv::circle(left, cv::Point(static_cast<int>(laser_px.x()), static_cast<int>(laser_px.y())), 6,
               cv::Scalar(0, 220, 255), 2, cv::LINE_AA);
  }
  if (best_px) {
    const cv::Point c(static_cast<int>(best_px->x()), static_cast<int>(best_px->y()));
    cv::drawMarker(left, c, cv::Scalar(255, 255, 255), cv::MARKER_TILTED_CROSS, 24, 3);
    cv::drawMarker(left, c, cv::Scalar(0, 0, 0), cv::MARKER_TILTED_CROSS, 24, 1);
  }
  cv::Mat out;
  cv::hconcat(left, right, out);
  return out;
}

cv::Mat GridSafePng(const LandingTruth& truth) {
  cv::Mat out;
  truth.safe.convertTo(out, CV_8UC1, 255);
  return out;
}

struct Settings {
  World world;
  std::string world_path;
  StereoRig rig;
  StereoRenderer::Options options;
  LanderSpec lander;
  double truth_cell_m = 0.1;
  double preview_scale = 1.0;
  std::filesystem::path out_dir;
};

// The truth summary: the grid, and the roomiest safe site that the left camera sees (the
// safe pixel farthest from any hazard), which is what a perfect SLAD would choose.
json SafeSiteSummary(const LandingTruth& truth, const ImageLandingTruth& image,
                     const StereoFrame& frame, std::optional<Eigen::Vector2d>* best_px) {
  int bx = -1, by = -1;
  float best = -1;
  for (int y = 0; y < image.safe_u8.rows; ++y)
    for (int x = 0; x < image.safe_u8.cols; ++x)
      if (image.safe_u8.at<unsigned char>(y, x) == 255 &&
          image.distance_to_hazard_m.at<float>(y, x) > best) {
        best = image.distance_to_hazard_m.at<float>(y, x);
        bx = x;
        by = y;
      }
  const int known =
      image.safe_u8.rows * image.safe_u8.cols - cv::countNonZero(image.safe_u8 == 128);
  const int safe_px = cv::countNonZero(image.safe_u8 == 255);
  json j = {{"lander_base_m", truth.lander.base_m},
            {"max_slope_deg", RadToDeg(truth.lander.max_slope_rad)},
            {"max_roughness_m", truth.lander.max_roughness_m},
            {"grid",
             {{"center_ne_m", {truth.grid.center_ne_m.x(), truth.grid.center_ne_m.y()}},
              {"size_m", truth.grid.size_m},
              {"cell_m", truth.grid.cell_m},
              {"cells", truth.grid.cells()},
              {"safe_cells", truth.safe_cells()},
              {"best_clearance_m", truth.best_clearance_m()}}},
            {"safe_fraction_grid",
             static_cast<double>(truth.safe_cells()) / (truth.safe.rows * truth.safe.cols)},
            {"safe_pixels", safe_px},
            {"safe_fraction_image", known > 0 ? static_cast<double>(safe_px) / known : 0.0},
            {"any_safe_site_in_view", bx >= 0}};
  if (bx >= 0) {
    const cv::Vec3f p = frame.left.point_ned.at<cv::Vec3f>(by, bx);
    j["roomiest_safe_site"] = {{"pixel", {bx, by}},
                               {"point_ned_m", {p[0], p[1], p[2]}},
                               {"clearance_m", std::isfinite(best) ? json(best) : json(nullptr)}};
    *best_px = Eigen::Vector2d(bx, by);
  } else {
    j["roomiest_safe_site"] = nullptr;
  }
  return j;
}

Status RenderSingle(const Settings& s, StereoRenderer* renderer, const VehiclePose& pose) {
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << "palace_render: rendering the stereo pair\n";
  auto frame = renderer->Render(pose, 0);
  if (!frame) return frame.error();
  const double render_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "palace_render: safe-landing truth of the ground in view\n";
  // On the world's ground (eval::TruthGridFor), at most 400 m a side; no grid (and no truth
  // files) when the view shows no ground.
  auto grid =
      eval::TruthGridFor(s.world, frame->left.point_ned, s.truth_cell_m, s.lander.base_m, 400.0);
  std::optional<LandingTruth> truth;
  ImageLandingTruth image_truth;
  if (grid) {
    auto t = ComputeLandingTruth(s.world, s.lander, *grid);
    if (!t) return t.error();
    truth = std::move(*t);
    image_truth = LandingTruthInImage(*truth, frame->left.point_ned);
  }
  const auto& dir = s.out_dir;
  const RigidTransform T_rig_from_inertial =
      (TInertialFromBody(pose) * TBodyFromRig(s.rig)).Inverse();
  PALACE_RETURN_IF_ERROR(WritePng(dir / "left.png", frame->left.grey_u8));
  PALACE_RETURN_IF_ERROR(WritePng(dir / "right.png", frame->right.grey_u8));
  PALACE_RETURN_IF_ERROR(WriteFloatMap(dir / "range.pfm", RangeWithNan(frame->left.range_m)));
  PALACE_RETURN_IF_ERROR(
      WriteFloatMap(dir / "points.pfm", PointsInRig(frame->left.point_ned, T_rig_from_inertial)));
  PALACE_RETURN_IF_ERROR(WritePng(dir / "object_id.png", ObjectIdPng(frame->left.object_id)));
  json truth_json;
  std::optional<Eigen::Vector2d> best_px;
  if (truth) {
    PALACE_RETURN_IF_ERROR(WritePng(dir / "safe.png", image_truth.safe_u8));
    PALACE_RETURN_IF_ERROR(
        WriteFloatMap(dir / "distance_to_hazard.pfm", image_truth.distance_to_hazard_m));
    PALACE_RETURN_IF_ERROR(WritePng(dir / "truth_grid_safe.png", GridSafePng(*truth)));
    PALACE_RETURN_IF_ERROR(
        WriteFloatMap(dir / "truth_grid_distance.pfm", truth->distance_to_hazard_m));
    PALACE_RETURN_IF_ERROR(WriteFloatMap(dir / "truth_grid_height.pfm", truth->height_m));
    truth_json = SafeSiteSummary(*truth, image_truth, *frame, &best_px);
  }
  cv::Mat preview = Preview(*frame, image_truth.safe_u8, best_px);
  if (s.preview_scale < 1.0)
    cv::resize(preview, preview, cv::Size(), s.preview_scale, s.preview_scale, cv::INTER_AREA);
  PALACE_RETURN_IF_ERROR(WritePng(dir / "preview.png", preview));
  const double height_m = -pose.p_inertial_m.z();
  json j = {{"world", s.world_path},
            {"pose", PoseJson(pose)},
            {"height_above_ground_m", height_m},
            {"camera_pitch_deg", RadToDeg(s.rig.camera_pitch_rad)},
            {"models",
             {{"left", "left.cahvor"},
              {"right", "right.cahvor"},
              {"frame", "rig (left camera frame)"},
              {"baseline_m", s.rig.baseline_m()},
              {"left_C_ned_m", Vec(frame->rig.left.C())},
              {"left_A_ned", Vec(frame->rig.left.A())},
              {"right_C_ned_m", Vec(frame->rig.right.C())}}},
            {"laser",
             {{"true_range_m", OptionalNumber(frame->laser_true_m)},
              {"measured_range_m", OptionalNumber(frame->laser_measured_m)},
              {"bias_m", renderer->laser_bias_m()}}},
            {"lighting_level", s.world.lighting.level},
            {"sensor",
             {{"exposure_gain", s.options.sensor.exposure_gain},
              {"noise_sigma_dn", s.options.sensor.noise_sigma_dn},
              {"seed", s.options.seed}}},
            {"objects_in_view", ObjectsInView(s.world, frame->left.object_id)},
            {"safe_site_truth", truth ? truth_json : json(nullptr)},
            {"render",
             {{"gl_renderer", renderer->gl_renderer()},
              {"triangles", renderer->triangle_count()},
              {"supersample", s.options.supersample},
              {"stereo_pair_ms", render_ms}}},
            {"palace_build", tools::BuildVersion()}};
  PALACE_RETURN_IF_ERROR(tools::WriteJsonFile(dir / "truth.json", j));
  std::cout << j.dump(2) << "\n";
  return Status::Ok();
}

Status RenderSequence(const Settings& s, StereoRenderer* renderer, const Trajectory& trajectory,
                      const std::optional<Eigen::Vector3d>& track_point, bool frame_truth) {
  const auto frames_dir = s.out_dir / "frames";
  std::filesystem::create_directories(frames_dir);
  const WorldRayCaster& caster = renderer->ray_caster();
  std::ofstream csv(s.out_dir / "frames.csv");
  csv << "frame,t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg,laser_true_m,"
         "laser_measured_m,track_u,track_v,track_visible\n";
  int visible_frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  StereoFrame storage;  // reused: no per-frame allocation of the images
  StereoFrame* frame = &storage;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto& sample = trajectory[i];
    if (Status st = renderer->RenderInto(sample.pose, i, frame); !st)
      return st.error().WithContext("frame " + std::to_string(i));
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu_", i);
    PALACE_RETURN_IF_ERROR(
        WritePng(frames_dir / (std::string(name) + "left.png"), frame->left.grey_u8));
    PALACE_RETURN_IF_ERROR(
        WritePng(frames_dir / (std::string(name) + "right.png"), frame->right.grey_u8));
    if (frame_truth) {
      PALACE_RETURN_IF_ERROR(WriteFloatMap(frames_dir / (std::string(name) + "range.pfm"),
                                           RangeWithNan(frame->left.range_m)));
      PALACE_RETURN_IF_ERROR(WritePng(frames_dir / (std::string(name) + "object_id.png"),
                                      ObjectIdPng(frame->left.object_id)));
    }
    std::string track = ",,0";
    if (track_point) {
      Eigen::Vector2d q;
      const auto& cam = frame->rig.left;
      bool visible = false;
      if (cam.Project(*track_point, &q)) {
        const Eigen::Vector3d d = *track_point - cam.C();
        const auto hit = caster.Cast(cam.C(), d.normalized());
        const bool inside = q.x() >= -0.5 && q.y() >= -0.5 && q.x() < cam.size().width_px - 0.5 &&
                            q.y() < cam.size().height_px - 0.5;
        visible = inside && (!hit || *hit > d.norm() - 0.01);
        char b[96];
        std::snprintf(b, sizeof(b), "%.4f,%.4f,%d", q.x(), q.y(), visible ? 1 : 0);
        track = b;
      }
      visible_frames += visible ? 1 : 0;
    }
    const auto& p = sample.pose;
    char row[320];
    std::snprintf(row, sizeof(row), "%zu,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%s,%s,", i, sample.t_s,
                  p.p_inertial_m.x(), p.p_inertial_m.y(), p.p_inertial_m.z(),
                  RadToDeg(p.attitude.roll_rad), RadToDeg(p.attitude.pitch_rad),
                  RadToDeg(p.attitude.yaw_rad),
                  frame->laser_true_m ? std::to_string(*frame->laser_true_m).c_str() : "",
                  frame->laser_measured_m ? std::to_string(*frame->laser_measured_m).c_str() : "");
    csv << row << track << "\n";
    std::fprintf(stderr, "\rpalace_render: frame %zu/%zu", i + 1, trajectory.size());
  }
  std::fprintf(stderr, "\n");
  if (!csv)
    return MakeError(ErrorCode::kIoError, (s.out_dir / "frames.csv").string() + ": write failed");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json j = {{"world", s.world_path},
            {"frames", trajectory.size()},
            {"duration_s", trajectory.back().t_s - trajectory.front().t_s},
            {"camera_pitch_deg", RadToDeg(s.rig.camera_pitch_rad)},
            {"models", {{"left", "left.cahvor"}, {"right", "right.cahvor"}}},
            {"frames_csv", "frames.csv"},
            {"track_point_ned_m", track_point ? Vec(*track_point) : json(nullptr)},
            {"track_visible_frames", visible_frames},
            {"laser_bias_m", renderer->laser_bias_m()},
            {"supersample", s.options.supersample},
            {"render_seconds", seconds},
            {"frames_per_second", static_cast<double>(trajectory.size()) / std::max(seconds, 1e-9)},
            {"palace_build", tools::BuildVersion()}};
  PALACE_RETURN_IF_ERROR(tools::WriteJsonFile(s.out_dir / "sequence.json", j));
  std::cout << j.dump(2) << "\n";
  return Status::Ok();
}

// In palace's data folder, which follows the program when its install prefix moves.
Expected<std::string> DefaultWorld() {
  auto dir = DataDir();
  if (!dir) return dir.error();
  return (*dir / "worlds" / "parking_lot.yaml").string();
}

// The numbers of the command line, each checked against its range.
struct RenderNumbers {
  double camera_pitch_deg = 0, exposure = 0, noise_sigma_dn = 0, seed = 0, lander_base_m = 0,
         max_slope_deg = 0, max_roughness_m = 0, truth_cell_m = 0, preview_scale = 0, lighting = 0,
         supersample = 0;
  GlBackend backend = GlBackend::kAuto;
};

// The first bad number is the one named (exit 2); --lighting defaults to the world's.
int ParseRenderNumbers(const tools::CliArgs& args, double world_lighting, RenderNumbers* n) {
  auto camera_pitch = args.Number("camera-pitch", kDefaultCameraPitchDeg, -90, 90);
  auto exposure = args.Number("exposure", 1.0, 0.05, 20);
  auto noise = args.Number("noise-sigma", 0.0, 0, 64);
  auto seed = args.Number("seed", 1, 0, 4294967295.0);
  auto base = args.Number("lander-base", 3.0, 0.5, 20);
  auto slope = args.Number("max-slope", 15, 0.1, 59);
  auto rough = args.Number("max-roughness", 0.15, 0.005, 5);
  auto cell = args.Number("truth-cell", 0.1, 0.01, 1);
  auto preview_scale = args.Number("preview-scale", 1, 0.1, 1);
  auto lighting = args.Number("lighting", world_lighting, 0, 1);
  auto supersample = args.Number("supersample", 1, 1, kMaxSupersample);
  for (const auto* e : {&camera_pitch, &exposure, &noise, &seed, &base, &slope, &rough, &cell,
                        &preview_scale, &lighting, &supersample})
    if (!*e) return Fail(e->error().message, 2);
  if (*supersample != std::floor(*supersample))
    return Fail("--supersample must be a whole number, got " + args.Get("supersample"), 2);
  PALACE_TOOL_ASSIGN_OR_FAIL(n->backend, ParseGlBackend(args.Get("gl-backend", "auto")),
                             tools::kExitUsage);
  n->camera_pitch_deg = *camera_pitch;
  n->exposure = *exposure;
  n->noise_sigma_dn = *noise;
  n->seed = *seed;
  n->lander_base_m = *base;
  n->max_slope_deg = *slope;
  n->max_roughness_m = *rough;
  n->truth_cell_m = *cell;
  n->preview_scale = *preview_scale;
  n->lighting = *lighting;
  n->supersample = *supersample;
  return tools::kExitOk;
}

// What to render: one pose (--pose, or a viewpoint of the world) or a trajectory; the camera
// pitch (a viewpoint's unless --camera-pitch is given) and the point to follow.
struct RenderShot {
  VehiclePose pose;
  std::optional<Trajectory> trajectory;
  double pitch_deg = 0;
  std::optional<Eigen::Vector3d> track_point;
};

int ParseRenderShot(const tools::CliArgs& args, const Settings& s, double camera_pitch_deg,
                    RenderShot* shot) {
  shot->pitch_deg = camera_pitch_deg;
  if (args.Has("pose")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> v, args.Numbers("pose", 6),
                               tools::kExitUsage);
    shot->pose.p_inertial_m = Eigen::Vector3d(v[0], v[1], v[2]);
    shot->pose.attitude = {DegToRad(v[3]), DegToRad(v[4]), DegToRad(v[5])};
    if (Status st = ValidatePoseOverWorld(shot->pose, s.world); !st)
      return Fail("--" + st.error().message);
  } else if (args.Has("trajectory")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(shot->trajectory, ReadTrajectoryCsv(args.Get("trajectory")),
                               tools::kExitFailure);
    for (std::size_t i = 0; i < shot->trajectory->size(); ++i)
      if (Status st = ValidatePoseOverWorld((*shot->trajectory)[i].pose, s.world); !st)
        return Fail(args.Get("trajectory") + ": sample " + std::to_string(i + 1) + ": " +
                    st.error().message);
  } else {
    const ViewpointSpec* view = args.Has("view") ? FindViewpoint(s.world, args.Get("view"))
                                : s.world.viewpoints.empty() ? nullptr
                                                             : &s.world.viewpoints.front();
    if (view == nullptr)
      return Fail(args.Has("view")
                      ? s.world_path + ": no viewpoint named '" + args.Get("view") + "'"
                      : s.world_path + ": has no viewpoints; give --pose");
    shot->pose.p_inertial_m = view->position_ned_m;
    shot->pose.attitude = view->attitude;
    if (!args.Has("camera-pitch")) shot->pitch_deg = RadToDeg(view->camera_pitch_rad);
  }
  if (args.Has("track-point")) {
    if (!shot->trajectory) return Fail("--track-point needs --trajectory", 2);
    PALACE_TOOL_ASSIGN_OR_FAIL(const std::vector<double> v, args.Numbers("track-point", 3),
                               tools::kExitUsage);
    shot->track_point = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  return tools::kExitOk;
}

// --left-model and --right-model, or the built-in rig; either at the camera pitch.
int SetUpRig(const tools::CliArgs& args, double pitch_deg, StereoRig* rig) {
  if (args.Has("left-model")) {
    PALACE_TOOL_ASSIGN_OR_FAIL(
        *rig, ReadStereoRig(args.Get("left-model"), args.Get("right-model"), DegToRad(pitch_deg)),
        tools::kExitFailure);
  } else {
    *rig = DefaultStereoRig();
    rig->camera_pitch_rad = DegToRad(pitch_deg);
  }
  return tools::kExitOk;
}

void ApplyRenderNumbers(const RenderNumbers& n, Settings* s) {
  s->options.backend = n.backend;
  s->options.sensor = {n.exposure, n.noise_sigma_dn};
  s->options.seed = static_cast<std::uint64_t>(n.seed);
  s->options.supersample = static_cast<int>(n.supersample);
  s->lander = {n.lander_base_m, DegToRad(n.max_slope_deg), n.max_roughness_m};
  s->truth_cell_m = n.truth_cell_m;
  s->preview_scale = n.preview_scale;
  s->world.lighting.level = n.lighting;
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(
      argc, argv, kUsage,
      {"world",         "lighting",     "pose",        "view",          "trajectory",
       "track-point",   "camera-pitch", "left-model",  "right-model",   "exposure",
       "noise-sigma",   "seed",         "supersample", "lander-base",   "max-slope",
       "max-roughness", "truth-cell",   "gl-backend",  "preview-scale", "output"},
      {"help", "frame-truth"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  if (!args.Has("output")) return Fail("an output folder is required (-o DIR)", 2);
  if (args.Has("pose") + args.Has("view") + args.Has("trajectory") > 1)
    return Fail("give one of --pose, --view and --trajectory", 2);
  if ((args.Has("left-model")) != (args.Has("right-model")))
    return Fail("--left-model and --right-model go together", 2);

  Settings s;
  PALACE_TOOL_ASSIGN_OR_FAIL(
      s.world_path, args.Has("world") ? Expected<std::string>(args.Get("world")) : DefaultWorld(),
      tools::kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(s.world, ReadWorld(s.world_path), tools::kExitFailure);
  RenderNumbers numbers;
  if (const int code = ParseRenderNumbers(args, s.world.lighting.level, &numbers);
      code != tools::kExitOk)
    return code;
  RenderShot shot;
  if (const int code = ParseRenderShot(args, s, numbers.camera_pitch_deg, &shot);
      code != tools::kExitOk)
    return code;
  if (const int code = SetUpRig(args, shot.pitch_deg, &s.rig); code != tools::kExitOk) return code;
  ApplyRenderNumbers(numbers, &s);
  s.out_dir = args.Get("output");
  std::error_code ec;
  std::filesystem::create_directories(s.out_dir, ec);
  if (ec) return Fail(s.out_dir.string() + ": cannot create (" + ec.message() + ")");

  PALACE_TOOL_ASSIGN_OR_FAIL(const auto renderer, StereoRenderer::Create(s.world, s.rig, s.options),
                             tools::kExitFailure);
  for (auto [model, name] :
       {std::pair{&s.rig.left, "left.cahvor"}, std::pair{&s.rig.right, "right.cahvor"}}) {
    PALACE_TOOL_CHECK(camera::WriteCameraModel(*model, (s.out_dir / name).string()),
                      tools::kExitFailure);
  }
  PALACE_TOOL_CHECK(shot.trajectory ? RenderSequence(s, renderer.get(), *shot.trajectory,
                                                     shot.track_point, args.Has("frame-truth"))
                                    : RenderSingle(s, renderer.get(), shot.pose),
                    tools::kExitFailure);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  return palace::tools::RunTool("palace_render", argc, argv, Run);
}
