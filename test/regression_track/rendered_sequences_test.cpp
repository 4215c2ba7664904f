// Regression (the targets of docs/tracking.md, "Rendered sequences"): palace_track on rendered
// sequences with truth — tracker drift and MPE error in a turbulent hover, a descent to 1.5 m,
// open-loop MPE with the true pixel, attitude delivered 0.25 s late (synchronised and not), and
// an occluder crossing the template. Each sequence is rendered once (palace_trajectory +
// palace_render, the parking lot) and measured by running `palace_track --sequence` and reading
// its stats.json and mpe.csv, so the tool is what is measured. Figures and commands:
// docs/tracking.md, "Rendered sequences".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/tool_run.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using palace::test::Tool;
using palace::test::ToolRun;

// The hover of thesis §4.2.2 over open asphalt of the parking lot (its "nominal" viewpoint),
// heading west; the tracked point is where the left camera's axis meets the ground, 6.9 m
// ahead (north −13.5: the left camera sits 0.5 m south of the body).
constexpr const char* kHoverCenter = "-13,16,-12";
constexpr const char* kHoverPoint = "-13.5,9.07,0";

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ','))
      fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

class RenderedSequences : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    s_dir = fs::temp_directory_path() / ("palace_regression_track_" + std::to_string(::getpid()));
    fs::remove_all(s_dir);
    fs::create_directories(s_dir);
    // 2 min at 5 Hz (600 frames: the CI time), high turbulence.
    Render("hover", "hover " + Center() + " --yaw -90 --duration 120 --rate 5 --turbulence 2",
           kHoverPoint);
    // 60° glide slope from 12 m, facing west toward (−13, 9); past 1.5 m (the final height is
    // 1.25 m nominal, so that medium turbulence cannot end it above 1.5 m). The point is on the
    // left camera's axis, which the glide keeps on it.
    Render("glide", "glide --start -13,15.93,-12 --target -13,9 --final-height 1.25 --turbulence 1",
           "-13.5,9,0");
    // 20 s hover at 10 Hz, medium turbulence: the occluder is painted into it (Occlusion).
    Render("occlusion", "hover " + Center() + " --yaw -90 --duration 20 --turbulence 1",
           kHoverPoint);
  }
  static void TearDownTestSuite() { fs::remove_all(s_dir); }
  static std::string Center() { return std::string("--center ") + kHoverCenter; }

  static void Render(const std::string& name, const std::string& trajectory_args,
                     const std::string& point) {
    const fs::path csv = s_dir / (name + ".csv");
    const ToolRun t = Tool("palace_trajectory " + trajectory_args + " -o " + csv.string());
    ASSERT_EQ(t.exit_code, 0) << t.output;
    const ToolRun r = Tool("palace_render --trajectory " + csv.string() + " --track-point " +
                           point + " -o " + (s_dir / name).string() + " > /dev/null");
    ASSERT_EQ(r.exit_code, 0) << r.output.substr(r.output.size() > 2000 ? r.output.size() - 2000
                                                                        : 0);
    // The point stays in view (and unoccluded) in every frame.
    const auto rows = ReadCsv(s_dir / name / "frames.csv");
    for (std::size_t i = 1; i < rows.size(); ++i)
      ASSERT_EQ(rows[i].back(), "1") << name << ": track point not visible in frame " << i - 1;
  }

  // Runs palace_track on a sequence; its stats.json.
  static json Track(const std::string& sequence, const std::string& args, const std::string& out) {
    const ToolRun r = Tool("palace_track -q --sequence " + (s_dir / sequence).string() + " " +
                           args + " -o " + (s_dir / out).string() + " > /dev/null");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(s_dir / out / "stats.json");
    const json stats = json::parse(in, nullptr, false);
    EXPECT_FALSE(stats.is_discarded());
    return stats;
  }
  static double Num(const json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }
  static void Print(const std::string& what, const json& s) {
    std::printf(
        "[track] %-34s drift final %.2f px max %.2f px | MPE horizontal RMS %.3f m max %.3f m, "
        "down RMS %.3f m, step max %.3f m | lost %d coasting %d | %.2f ms/frame\n",
        what.c_str(), Num(s["drift"]["final_px"]), Num(s["drift"]["max_px"]),
        Num(s["mpe"]["rms_horizontal_m"]), Num(s["mpe"]["max_horizontal_m"]),
        Num(s["mpe"]["rms_down_m"]), Num(s["mpe"]["max_error_step_m"]), s["lost_frames"].get<int>(),
        s["coasting_frames"].get<int>(), Num(s["mean_ms"]));
  }
  static fs::path s_dir;
};
fs::path RenderedSequences::s_dir;

// Thesis §4.2.2: ≈ 10 px drift and < 1 m error in hover. Targets: ≤ 3 px, ≤ 0.3 m RMS.
TEST_F(RenderedSequences, HoverHighTurbulence) {
  const json s = Track("hover", "", "hover_out");
  Print("hover 120 s, turbulence 2", s);
  EXPECT_EQ(s["frames"], 601);
  EXPECT_EQ(s["lost_frames"], 0);
  EXPECT_LE(Num(s["drift"]["final_px"]), 3.0);
  EXPECT_LE(Num(s["mpe"]["rms_horizontal_m"]), 0.3);
  EXPECT_EQ(s["mpe"]["valid_frames"], 601);
  EXPECT_TRUE(fs::exists(s_dir / "hover_out" / "contact_sheet.png"));
  const auto mpe = ReadCsv(s_dir / "hover_out" / "mpe.csv");
  ASSERT_EQ(mpe.size(), 602u);
  EXPECT_EQ(mpe[0][0], "frame");
  EXPECT_EQ(mpe[0][12], "error_horizontal_m");
}

// Thesis §4.2.3: 0.4 m error, the feature lost at 2.5–3 m. Targets: ≤ 0.2 m RMS, no loss to
// 1.5 m. The default 81 px window (±30 px) loses the feature near 1.8 m, where medium
// turbulence's 8 cm per-frame position jitter moves it ~20 px σ per frame: the descent runs
// with a 121 px window; the default's result is printed.
TEST_F(RenderedSequences, DescentTo1500mm) {
  const auto frames = ReadCsv(s_dir / "glide" / "frames.csv");
  double min_height_m = 1e9;
  for (std::size_t i = 1; i < frames.size(); ++i)
    min_height_m = std::min(min_height_m, -std::stod(frames[i][4]));
  std::printf("[track] glide: %zu frames, lowest true height %.2f m\n", frames.size() - 1,
              min_height_m);
  EXPECT_LE(min_height_m, 1.5);
  const json s = Track("glide", "--search 121", "glide_out");
  Print("glide 12 -> 1.5 m, search 121", s);
  EXPECT_EQ(s["lost_frames"], 0);
  EXPECT_EQ(s["coasting_frames"], 0);
  EXPECT_LE(Num(s["mpe"]["rms_horizontal_m"]), 0.2);
  EXPECT_EQ(s["mpe"]["invalid_frames"], 0);
  Print("glide 12 -> 1.5 m, search 81", Track("glide", "", "glide_81"));
}

// Open loop, the true pixel: the estimate's own error (laser bias and noise, sim/rangefinder).
// Thesis ≈ 10 cm at 12 m; target ≤ 3 cm.
TEST_F(RenderedSequences, OpenLoopTruePixel) {
  const json s = Track("hover", "--true-pixel", "hover_true");
  Print("hover, true pixel (open loop)", s);
  EXPECT_LE(Num(s["mpe"]["rms_horizontal_m"]), 0.03);
  EXPECT_EQ(s["mpe"]["valid_frames"], 601);
}

// Thesis §3.4: attitude 0.25 s late. Synchronised: only latency; unsynchronised: the hover
// figures are lost (by the tracker's stale rotation prediction as well as by MPE's).
TEST_F(RenderedSequences, AttitudeDelivered250msLate) {
  const json sync = Track("hover", "--attitude-delay-s 0.25", "hover_late_sync");
  Print("attitude 0.25 s late, synchronised", sync);
  EXPECT_LE(Num(sync["drift"]["final_px"]), 3.0);
  EXPECT_LE(Num(sync["mpe"]["rms_horizontal_m"]), 0.3);
  EXPECT_NEAR(Num(sync["mpe"]["mean_latency_ms"]), 250, 1);
  const json late = Track("hover", "--attitude-delay-s 0.25 --no-sync", "hover_late_nosync");
  Print("attitude 0.25 s late, --no-sync", late);
  EXPECT_GT(Num(late["mpe"]["rms_horizontal_m"]), 0.3);
  // MPE alone (the true pixel): the stale attitude's own error.
  const json mpe_only =
      Track("hover", "--attitude-delay-s 0.25 --no-sync --true-pixel", "hover_late_true");
  Print("attitude 0.25 s late, --no-sync, true pixel", mpe_only);
  EXPECT_GT(Num(mpe_only["mpe"]["rms_horizontal_m"]), 0.3);
}

// A car driving through the template for ≥ 1 s. The renderer's worlds are static, so the car
// is PAINTED into the rendered images before tracking: a dark 170 × 70 px rectangle (a 4.5 m ×
// 1.8 m car at the 14 m range) moving right at 12 px per frame, centred on the true pixel's
// row, covering the template in frames 77–89 (1.3 s at 10 Hz).
TEST_F(RenderedSequences, PaintedOccluder) {
  const fs::path dir = s_dir / "occlusion";
  const auto frames = ReadCsv(dir / "frames.csv");
  constexpr int kFirst = 75, kLast = 92;
  for (int k = kFirst; k <= kLast; ++k) {
    const auto& row = frames[static_cast<std::size_t>(k + 1)];
    const double u = std::stod(row[10]), v = std::stod(row[11]);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d_left.png", k);
    const std::string path = (dir / "frames" / name).string();
    cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << path;
    const double centre_u = u - 100 + 12.0 * (k - kFirst);
    const cv::Rect car(static_cast<int>(std::lround(centre_u - 85)),
                       static_cast<int>(std::lround(v - 35)), 170, 70);
    cv::rectangle(image, car, cv::Scalar(25), cv::FILLED);
    ASSERT_TRUE(cv::imwrite(path, image));
  }
  const json s = Track("occlusion", "", "occlusion_out");
  Print("painted occluder, 13 frames", s);
  EXPECT_GE(Num(s["coasting_frames"]) + Num(s["lost_frames"]), 1);
  EXPECT_LE(Num(s["mpe"]["max_error_step_m"]), 0.3);
  // Back on the same ground point: the drift after the occluder within 1 px of the drift just
  // before it.
  const auto track = ReadCsv(s_dir / "occlusion_out" / "track.csv");
  auto error_px = [&](int k) {
    const auto& t = track[static_cast<std::size_t>(k + 1)];
    const auto& f = frames[static_cast<std::size_t>(k + 1)];
    return std::hypot(std::stod(t[2]) - std::stod(f[10]), std::stod(t[3]) - std::stod(f[11]));
  };
  int reacquired_at = -1;
  for (int k = kFirst; k < static_cast<int>(track.size()) - 1; ++k)
    if (track[static_cast<std::size_t>(k + 1)][5] == "reacquired") {
      reacquired_at = k;
      break;
    }
  ASSERT_GE(reacquired_at, 0) << "never reacquired";
  const double before = error_px(kFirst - 1), after = error_px(reacquired_at + 5);
  std::printf("[track] occluder: reacquired at frame %d; error %.2f px before, %.2f px after\n",
              reacquired_at, before, after);
  EXPECT_LE(std::abs(after - before), 1.0);
}

}  // namespace
