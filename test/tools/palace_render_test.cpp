// palace_render end to end: outputs, determinism, sequences with a tracked point, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "palace/core/pfm.hpp"
#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;

// A small lot: one 0.5 m box (object id 1) in front of a hovering rig.
constexpr const char* kRenderWorld = R"(name: render test
ground: {size_m: [80, 80], texture_seed: 3, albedo: 0.35}
boxes:
  - {center_ne_m: [8, 0], heading_deg: 20, size_m: [1.2, 0.8, 0.5], albedo: 0.6}
viewpoints:
  - {name: hover, position_ned_m: [0, 0, -10], attitude_deg: [0, 0, 0], camera_pitch_deg: -60}
)";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class RenderTool : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    Write("lot.yaml", kRenderWorld);
  }
  ToolRun Render(const std::string& args, const std::string& out) {
    return Tool("palace_render --world " + Path("lot.yaml") + " " + args + " -o " + Path(out));
  }
};

TEST_F(RenderTool, HelpAndUsageErrors) {
  const ToolRun help = Tool("palace_render --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--pose N,E,D,ROLL,PITCH,YAW"), std::string::npos);
  EXPECT_NE(help.output.find("--camera-pitch DEG"), std::string::npos);
  EXPECT_NE(help.output.find("--supersample N"), std::string::npos);
  EXPECT_EQ(Tool("palace_render --frobnicate").exit_code, 2);
  EXPECT_EQ(Tool("palace_render --pose 0,0,-10,0,0,0").exit_code, 2);  // no -o
}

TEST_F(RenderTool, ImpossiblePosesAndBadWorldsNameTheField) {
  const ToolRun under = Render("--pose 0,0,3,0,0,0", "a");
  EXPECT_EQ(under.exit_code, 1);
  EXPECT_NE(under.output.find("D = 3"), std::string::npos) << under.output;
  const ToolRun nan = Render("--pose 0,nan,-10,0,0,0", "b");
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.output.find("--pose: 'nan' is not a finite number"), std::string::npos)
      << nan.output;
  const ToolRun few = Render("--pose 0,0,-10", "c");
  EXPECT_EQ(few.exit_code, 2);
  Write("bad.yaml", "ground: {size_m: [80, 80], colour: red}\n");
  const ToolRun bad =
      Tool("palace_render --world " + Path("bad.yaml") + " --pose 0,0,-10,0,0,0 -o " + Path("d"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("ground.colour"), std::string::npos) << bad.output;
  const ToolRun pitch = Render("--view hover --camera-pitch -120", "e");
  EXPECT_EQ(pitch.exit_code, 2);
  EXPECT_EQ(Render("--view hover --lighting 1.5", "g").exit_code, 2);
  const ToolRun view = Render("--view nowhere", "f");
  EXPECT_EQ(view.exit_code, 1);
  EXPECT_NE(view.output.find("no viewpoint named 'nowhere'"), std::string::npos);
}

TEST_F(RenderTool, SingleFrameOutputsAgreeWithEachOther) {
  const ToolRun r = Render("--view hover --noise-sigma 2 --seed 7", "one");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat left = cv::imread(Path("one/left.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(left.type(), CV_8UC1);
  EXPECT_EQ(left.cols, 640);
  EXPECT_EQ(left.rows, 480);
  const cv::Mat ids = cv::imread(Path("one/object_id.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ids.type(), CV_16UC1);
  auto range = palace::ReadPfm(Path("one/range.pfm"));
  ASSERT_TRUE(range) << range.error().message;
  auto points = palace::ReadPfm(Path("one/points.pfm"));
  ASSERT_TRUE(points);
  EXPECT_EQ(points->channels, 3);
  // Range is the length of the rig-frame point (the left camera is the rig origin).
  int box_pixels = 0;
  for (int y = 0; y < 480; y += 7) {
    for (int x = 0; x < 640; x += 7) {
      const double r_m = static_cast<double>(range->at(x, y));
      const double norm = std::sqrt(std::pow(static_cast<double>(points->at(x, y, 0)), 2) +
                                    std::pow(static_cast<double>(points->at(x, y, 1)), 2) +
                                    std::pow(static_cast<double>(points->at(x, y, 2)), 2));
      ASSERT_TRUE(std::isfinite(r_m));
      EXPECT_NEAR(norm, r_m, 1e-4 * r_m);
      box_pixels += ids.at<unsigned short>(y, x) == 1 ? 1 : 0;
    }
  }
  EXPECT_GT(box_pixels, 5);
  const auto truth = nlohmann::json::parse(ReadFile(Path("one/truth.json")));
  const double laser = truth["laser"]["true_range_m"];
  // θc = −60° from 10 m: the optical axis meets the ground 10 / sin 60° away.
  EXPECT_NEAR(laser, 10.0 / std::sin(60.0 * M_PI / 180.0), 1e-3);
  EXPECT_TRUE(truth["safe_site_truth"]["any_safe_site_in_view"].get<bool>());
  EXPECT_EQ(truth["palace_build"].get<std::string>().rfind("palace ", 0), 0u);
  // The roomiest safe site seen is safe in safe.png and at least half a base from the box.
  const auto site = truth["safe_site_truth"]["roomiest_safe_site"];
  EXPECT_GT(site["clearance_m"].get<double>(), 1.5);
  EXPECT_EQ(truth["objects_in_view"][1]["kind"], "box");
  const cv::Mat safe = cv::imread(Path("one/safe.png"), cv::IMREAD_UNCHANGED);
  // The box's pixels are unsafe; the open ground far from it is safe.
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 7)
      if (ids.at<unsigned short>(y, x) == 1) {
        EXPECT_EQ(safe.at<unsigned char>(y, x), 0);
      }
  EXPECT_GT(cv::countNonZero(safe == 255), 100000);
  EXPECT_EQ(safe.at<unsigned char>(site["pixel"][1].get<int>(), site["pixel"][0].get<int>()), 255);
  for (const char* f : {"right.png", "preview.png", "left.cahvor", "right.cahvor",
                        "distance_to_hazard.pfm", "truth_grid_safe.png", "truth_grid_height.pfm"})
    EXPECT_TRUE(palace::test::fs::exists(Path(std::string("one/") + f))) << f;
}

TEST_F(RenderTool, SameSeedSameBytes) {
  ASSERT_EQ(Render("--view hover --noise-sigma 3 --seed 5", "a").exit_code, 0);
  ASSERT_EQ(Render("--view hover --noise-sigma 3 --seed 5", "b").exit_code, 0);
  ASSERT_EQ(Render("--view hover --noise-sigma 3 --seed 6 --lighting 0.5", "c").exit_code, 0);
  for (const char* f : {"left.png", "right.png", "range.pfm", "object_id.png", "safe.png"}) {
    EXPECT_EQ(ReadFile(Path(std::string("a/") + f)), ReadFile(Path(std::string("b/") + f))) << f;
  }
  EXPECT_NE(ReadFile(Path("a/left.png")), ReadFile(Path("c/left.png")));
  // Half the light, about half the grey level.
  const double full = cv::mean(cv::imread(Path("a/left.png"), cv::IMREAD_GRAYSCALE))[0];
  const double half = cv::mean(cv::imread(Path("c/left.png"), cv::IMREAD_GRAYSCALE))[0];
  EXPECT_NEAR(half / full, 0.5, 0.05);
  EXPECT_EQ(ReadFile(Path("a/range.pfm")), ReadFile(Path("c/range.pfm")));  // truth is noise-free
}

// --supersample anti-aliases the grey images; the truth is the exact ray cast either way (up
// to a few pixels where the box meets the ground, whose candidate triangles differ).
TEST_F(RenderTool, SupersampleChangesTheImagesNotTheTruth) {
  ASSERT_EQ(Render("--view hover", "s1").exit_code, 0);
  const ToolRun r = Render("--view hover --supersample 2", "s2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto truth = nlohmann::json::parse(ReadFile(Path("s2/truth.json")));
  EXPECT_EQ(truth["render"]["supersample"], 2);
  EXPECT_NE(ReadFile(Path("s1/left.png")), ReadFile(Path("s2/left.png")));
  const cv::Mat ids1 = cv::imread(Path("s1/object_id.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat ids2 = cv::imread(Path("s2/object_id.png"), cv::IMREAD_UNCHANGED);
  auto a = palace::ReadPfm(Path("s1/range.pfm"));
  auto b = palace::ReadPfm(Path("s2/range.pfm"));
  ASSERT_TRUE(a && b);
  ASSERT_EQ(ids1.size(), ids2.size());
  int differ = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      differ += ids1.at<unsigned short>(y, x) != ids2.at<unsigned short>(y, x) ||
                        std::abs(a->at(x, y) - b->at(x, y)) > 1e-5f * a->at(x, y)
                    ? 1
                    : 0;
  EXPECT_LE(differ, 10);
  const ToolRun four = Render("--view hover --supersample 4", "s4");
  EXPECT_EQ(four.exit_code, 2);
  EXPECT_NE(four.output.find("--supersample must be in [1, 3], got 4"), std::string::npos)
      << four.output;
  const ToolRun half = Render("--view hover --supersample 1.5", "s5");
  EXPECT_EQ(half.exit_code, 2);
  EXPECT_NE(half.output.find("--supersample must be a whole number, got 1.5"), std::string::npos)
      << half.output;
}

TEST_F(RenderTool, SequenceReportsTheTrackedPointsTruePixel) {
  const ToolRun traj = Tool("palace_trajectory hover --center 0,0,-10 --duration 0.3 --seed 2 -o " +
                            Path("hover.csv"));
  ASSERT_EQ(traj.exit_code, 0) << traj.output;
  // The box's top centre: 0.5 m up.
  const ToolRun r =
      Render("--trajectory " + Path("hover.csv") + " --track-point 8,0,-0.5 --frame-truth", "seq");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(Path("seq/frames.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("frame,t_s,north_m", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ','))
      f.push_back(x);
    ASSERT_EQ(f.size(), 13u) << line;
    EXPECT_EQ(f[12], "1") << line;  // visible
    const double u = std::stod(f[10]), v = std::stod(f[11]);
    char name[64];
    std::snprintf(name, sizeof(name), "seq/frames/%06d_object_id.png", rows);
    const cv::Mat ids = cv::imread(Path(name), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(ids.empty()) << name;
    EXPECT_EQ(
        ids.at<unsigned short>(static_cast<int>(std::lround(v)), static_cast<int>(std::lround(u))),
        1);
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  const auto summary = nlohmann::json::parse(ReadFile(Path("seq/sequence.json")));
  EXPECT_EQ(summary["frames"], 4);
  EXPECT_EQ(summary["track_visible_frames"], 4);
  EXPECT_EQ(summary["palace_build"].get<std::string>().rfind("palace ", 0), 0u);
  const ToolRun bad = Tool("palace_trajectory glide --final-height 40 -o " + Path("g.csv"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("final height"), std::string::npos);
}

}  // namespace
