// palace_render_board: synthetic stereo calibration images with exact ground truth.
//
//   palace_render_board -o DIR [--board SPEC] [--views N] [--seed N] [--left MODEL --right MODEL]
//                       [--blur PX] [--noise DN] [--supersample N]
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/calib/board.hpp"
#include "palace/calib/synthetic_board.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/io/image_file.hpp"

namespace {

using palace::tools::Fail;

using palace::RigidTransform;
using palace::calib::BoardSpec;
using palace::camera::CahvorModel;

constexpr const char* kUsage = R"(usage: palace_render_board -o DIR [options]

Renders synthetic stereo calibration images of a board with exact ground truth: board poses
at varied distances and tilts that put the board in every region of both images (corners,
edges, centre), imaged through CAHVOR models by supersampled ray casting, then blurred and
given sensor noise.

options:
  -o, --output DIR     output folder (created if missing)
  --board SPEC         board, TYPE:COLSxROWS:SPACING_M[:DOT_DIAMETER_M]
                       (default dots:10x7:0.04, 16 mm dots)
  --views N            stereo views to render (default 20)
  --corner-views N     views per camera (0..4, default 4) with the board deep in one of that
                       camera's image corners, where it need not be visible to the other
                       camera (thesis §2.1.1 step 1: distortion is observable only there)
  --seed N             seed of the poses and the noise, 0..4294967295 (default 1)
  --left MODEL         left camera model (.cahvor/.cahv/.cmod/.yaml); with --right.
  --right MODEL        right camera model, in the same frame as the left one.
                       Default: the built-in rig (640x480, 520 px focal length, mild barrel
                       distortion, 0.30 m baseline), models in the left camera's frame
  --blur PX            Gaussian blur sigma in pixels (default 0.6; 0 = none)
  --noise DN           Gaussian noise sigma in grey levels (default 2; 0 = none)
  --supersample N      sub-samples per pixel along each axis, 1..16 (default 3)
  -h, --help           this text
  --version            the sources it was built from

Writes DIR/left_NN.png and DIR/right_NN.png per view, DIR/truth_left.cahvor and
DIR/truth_right.cahvor (the models used), and DIR/truth.json: the board, both models (C, A,
H, V, O, R and intrinsics), the baseline, and per view its kind (stereo, left_corner,
right_corner; corner views come after the stereo views), the pose T_left_from_board (the
models' frame from the board frame: R row-major, t in metres) and the true pixel of every
feature in each image (the model's projection of its board point, which may lie outside the
other camera's image in a corner view; pixel (0, 0) is the centre of the top-left pixel). The same arguments give byte-identical files.

Exit status: 0 success, 1 failure (unreadable model, board that does not fit, write error),
2 bad command line.
)";

using palace::tools::kExitFailure;
using palace::tools::kExitOk;
using palace::tools::kExitUsage;

template <typename T>
bool ParseNumber(const std::string& text, T& value) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

struct Arguments {
  std::string output;
  std::string board = "dots:10x7:0.04";
  int views = 20;
  int corner_views = 4;
  std::uint32_t seed = 1;
  std::string left_model;
  std::string right_model;
  palace::calib::BoardRenderOptions render;
};

// Parses argv into args (the shared parser, cli_args.hpp); returns an exit code to stop with
// (after printing), or nullopt.
std::optional<int> ParseArguments(int argc, char** argv, Arguments& args) {
  PALACE_TOOL_ASSIGN_OR_FAIL(
      const palace::tools::CliArgs cli,
      palace::tools::CliArgs::Parse(argc, argv,
                                    {"output", "board", "views", "corner-views", "seed", "left",
                                     "right", "blur", "noise", "supersample"},
                                    {"help"}),
      kExitUsage);
  if (cli.Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!cli.positional().empty()) return Fail("unknown option: " + cli.positional()[0], kExitUsage);
  // Each value checked in place, with what it expects.
  const auto bad = [&cli](const std::string& name, const std::string& expected) {
    return Fail("--" + name + " expects " + expected + ", got \"" + cli.Get(name) + "\"",
                kExitUsage);
  };
  args.output = cli.Get("output", args.output);
  args.board = cli.Get("board", args.board);
  args.left_model = cli.Get("left");
  args.right_model = cli.Get("right");
  if (cli.Has("views") &&
      (!ParseNumber(cli.Get("views"), args.views) || args.views < 1 || args.views > 10000))
    return bad("views", "a count in 1..10000");
  if (cli.Has("corner-views") && (!ParseNumber(cli.Get("corner-views"), args.corner_views) ||
                                  args.corner_views < 0 || args.corner_views > 4))
    return bad("corner-views", "a count in 0..4");
  if (cli.Has("seed") && !ParseNumber(cli.Get("seed"), args.seed))
    return bad("seed", "an integer in 0..4294967295");
  if (cli.Has("blur") && (!ParseNumber(cli.Get("blur"), args.render.blur_sigma_px) ||
                          !(args.render.blur_sigma_px >= 0.0 && args.render.blur_sigma_px <= 50.0)))
    return bad("blur", "a sigma in pixels in [0, 50]");
  if (cli.Has("noise") &&
      (!ParseNumber(cli.Get("noise"), args.render.noise_sigma_dn) ||
       !(args.render.noise_sigma_dn >= 0.0 && args.render.noise_sigma_dn <= 255.0)))
    return bad("noise", "a sigma in grey levels in [0, 255]");
  if (cli.Has("supersample") && (!ParseNumber(cli.Get("supersample"), args.render.supersample) ||
                                 args.render.supersample < 1 || args.render.supersample > 16))
    return bad("supersample", "an integer in 1..16");
  if (args.output.empty()) return Fail("missing -o DIR", kExitUsage);
  if (args.left_model.empty() != args.right_model.empty()) {
    return Fail("--left and --right must be given together", kExitUsage);
  }
  return std::nullopt;
}

// Noise seeds of the images: distinct per view and camera, decorrelated by splitmix64's
// finaliser so that neighbouring views do not get related mt19937 streams.
std::uint32_t ImageSeed(std::uint32_t seed, int view, int camera) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^
                    (static_cast<std::uint64_t>(view) << 1) ^ static_cast<std::uint64_t>(camera);
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z >> 32);
}

nlohmann::json Vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json PoseJson(const RigidTransform& T) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      R.push_back(T.R(r, c));
  }
  return {{"R", R}, {"t", Vec(T.t)}};
}

nlohmann::json ModelJson(const CahvorModel& model, const std::string& file) {
  nlohmann::json j = {
      {"file", file},        {"size", {model.size().width_px, model.size().height_px}},
      {"C", Vec(model.C())}, {"A", Vec(model.A())},
      {"H", Vec(model.H())}, {"V", Vec(model.V())},
      {"O", Vec(model.O())}, {"R", Vec(model.R())}};
  const auto intrinsics = model.ToIntrinsics();
  if (intrinsics) {
    const auto& [in, pose] = *intrinsics;
    j["intrinsics"] = {{"fx", in.fx_px}, {"fy", in.fy_px},        {"cx", in.cx_px},
                       {"cy", in.cy_px}, {"alpha", in.alpha_rad}, {"beta", in.beta_rad},
                       {"r0", in.r0},    {"r1", in.r1},           {"r2", in.r2}};
    j["T_frame_from_camera"] = PoseJson(pose);
  } else {
    j["intrinsics"] = nullptr;  // a skewed imager has no fx/fy/cx/cy form
  }
  return j;
}

nlohmann::json PixelsJson(const std::vector<Eigen::Vector2d>& pixels) {
  nlohmann::json list = nlohmann::json::array();
  for (const Eigen::Vector2d& q : pixels)
    list.push_back({q.x(), q.y()});
  return list;
}

std::string ImageName(const char* side, int view, int digits) {
  std::string number = std::to_string(view);
  if (static_cast<int>(number.size()) < digits) {
    number.insert(0, static_cast<std::size_t>(digits) - number.size(), '0');
  }
  return std::string(side) + "_" + number + ".png";
}

// --left and --right in place of the built-in rig; each must know its image size.
int ReadRigModels(const Arguments& args, palace::calib::SyntheticRig* rig) {
  PALACE_TOOL_ASSIGN_OR_FAIL(rig->left, palace::camera::ReadCahvorModel(args.left_model),
                             kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(rig->right, palace::camera::ReadCahvorModel(args.right_model),
                             kExitFailure);
  if (!rig->left.size().known() || !rig->right.size().known()) {
    return Fail((rig->left.size().known() ? args.right_model : args.left_model) +
                ": the model has no image size (a \"Dimensions = W H\" line)");
  }
  return kExitOk;
}

// One view to render: the board's pose and its kind (stereo, left_corner, right_corner).
using BoardView = std::pair<RigidTransform, const char*>;

// Stereo views first, then each camera's corner views.
std::vector<BoardView> ListBoardViews(const Arguments& args, const palace::calib::SyntheticRig& rig,
                                      const BoardSpec& spec,
                                      const std::vector<RigidTransform>& poses) {
  std::vector<BoardView> all_views;
  for (const auto& T : poses)
    all_views.emplace_back(T, "stereo");
  for (int camera = 0; camera < 2; ++camera) {
    const auto corner = palace::calib::GenerateCornerPoses(camera == 0 ? rig.left : rig.right, spec,
                                                           args.seed + 1 + camera);
    for (std::size_t k = 0; k < corner.size() && static_cast<int>(k) < args.corner_views; ++k) {
      all_views.emplace_back(corner[k], camera == 0 ? "left_corner" : "right_corner");
    }
  }
  return all_views;
}

// Both images of every view, written as they are rendered; *views gets each view's truth.
int RenderBoardViews(const Arguments& args, const BoardSpec& spec,
                     const std::vector<BoardView>& all_views,
                     const palace::calib::BoardRenderer* const (&renderers)[2],
                     const std::filesystem::path& dir, nlohmann::json* views) {
  const int total = static_cast<int>(all_views.size());
  const int digits = std::max(2, static_cast<int>(std::to_string(total - 1).size()));
  for (int v = 0; v < total; ++v) {
    const RigidTransform& T = all_views[static_cast<std::size_t>(v)].first;
    nlohmann::json view = {{"index", v},
                           {"kind", all_views[static_cast<std::size_t>(v)].second},
                           {"T_left_from_board", PoseJson(T)}};
    for (int camera = 0; camera < 2; ++camera) {
      const bool left = camera == 0;
      const palace::calib::BoardRenderer& renderer = *renderers[camera];
      palace::calib::BoardRenderOptions options = args.render;
      options.seed = ImageSeed(args.seed, v, camera);
      PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const cv::Mat image, renderer.Render(T, spec, options),
                                         kExitFailure, "view " + std::to_string(v));
      const std::string name = ImageName(left ? "left" : "right", v, digits);
      const std::string path = (dir / name).string();
      bool ok = false;
      try {
        ok = cv::imwrite(path, image);
      } catch (const cv::Exception& e) {
        return Fail("writing " + path + ": " + e.what());
      }
      if (!ok) return Fail("writing " + path + " failed");
      view[left ? "left_image" : "right_image"] = name;
      view[left ? "left_px" : "right_px"] =
          PixelsJson(palace::calib::ProjectBoardFeatures(renderer.model(), T, spec));
    }
    views->push_back(std::move(view));
    std::cerr << "rendered " << (v + 1) << "/" << total << "\n";
  }
  return kExitOk;
}

nlohmann::json TruthJson(const Arguments& args, const BoardSpec& spec,
                         const palace::calib::SyntheticRig& rig, nlohmann::json views) {
  nlohmann::json truth = {
      {"generator", "palace_render_board"},
      {"board", palace::calib::ToString(spec)},
      {"board_type", spec.type == palace::calib::BoardType::kDots ? "dots" : "chess"},
      {"cols", spec.cols},
      {"rows", spec.rows},
      {"spacing_m", spec.spacing_m},
      {"dot_diameter_m", spec.dot_diameter_ratio * spec.spacing_m},
      {"margin_m", args.render.margin_spacings * spec.spacing_m},
      {"seed", args.seed},
      {"supersample", args.render.supersample},
      {"blur_sigma_px", args.render.blur_sigma_px},
      {"noise_sigma_dn", args.render.noise_sigma_dn},
      {"models",
       {{"left", ModelJson(rig.left, "truth_left.cahvor")},
        {"right", ModelJson(rig.right, "truth_right.cahvor")}}},
      {"baseline_m", (rig.right.C() - rig.left.C()).norm()},
      {"views", std::move(views)}};
  // The right camera relative to the left, from the models' camera frames.
  const auto left_pose = rig.left.ToIntrinsics();
  const auto right_pose = rig.right.ToIntrinsics();
  if (left_pose && right_pose) {
    truth["T_left_from_right"] = PoseJson(left_pose->second.Inverse() * right_pose->second);
  }
  return truth;
}

int WriteTruth(const std::string& truth_path, const nlohmann::json& truth) {
  std::ofstream out(truth_path, std::ios::binary | std::ios::trunc);
  if (!out) return Fail("cannot open " + truth_path + " for writing");
  out << truth.dump(2) << "\n";
  out.close();
  if (!out) return Fail("writing " + truth_path + " failed");
  return kExitOk;
}

int Run(const Arguments& args) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const BoardSpec spec, palace::calib::ParseBoardSpec(args.board),
                             kExitUsage);
  palace::calib::SyntheticRig rig = palace::calib::DefaultSyntheticRig();
  if (!args.left_model.empty()) {
    if (const int code = ReadRigModels(args, &rig); code != kExitOk) return code;
  }
  const std::vector<RigidTransform> poses =
      palace::calib::GenerateBoardPoses(rig, spec, args.views, args.seed);
  if (static_cast<int>(poses.size()) < args.views) {
    return Fail("could place only " + std::to_string(poses.size()) + " of " +
                std::to_string(args.views) + " views of " + args.board +
                " wholly inside both images; use a smaller board");
  }

  std::error_code ec;
  std::filesystem::create_directories(args.output, ec);
  if (ec) return Fail("cannot create " + args.output + ": " + ec.message());
  const std::filesystem::path dir(args.output);
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      const auto left_renderer,
      palace::calib::BoardRenderer::Create(rig.left, args.render.supersample), kExitFailure,
      "left model");
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(
      const auto right_renderer,
      palace::calib::BoardRenderer::Create(rig.right, args.render.supersample), kExitFailure,
      "right model");
  for (const auto& [model, name] :
       {std::pair{&rig.left, "truth_left.cahvor"}, std::pair{&rig.right, "truth_right.cahvor"}}) {
    PALACE_TOOL_CHECK(palace::camera::WriteCameraModel(*model, (dir / name).string()),
                      kExitFailure);
  }

  nlohmann::json views = nlohmann::json::array();
  if (const int code = RenderBoardViews(args, spec, ListBoardViews(args, rig, spec, poses),
                                        {&left_renderer, &right_renderer}, dir, &views);
      code != kExitOk)
    return code;
  return WriteTruth((dir / "truth.json").string(), TruthJson(args, spec, rig, std::move(views)));
}

}  // namespace

int Main(int argc, char** argv) {
  palace::io::SilenceOpenCvLogging();
  Arguments args;
  if (const std::optional<int> stop = ParseArguments(argc, argv, args)) return *stop;
  return Run(args);
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_render_board", argc, argv, Main, /*usage_hint=*/true);
}
