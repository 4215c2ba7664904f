// palace_stereo end to end on a rendered pair, and on bad input.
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

constexpr const char* kStereoWorld = R"(name: stereo test
ground: {size_m: [80, 80], texture_seed: 5, albedo: 0.35}
boxes:
  - {center_ne_m: [6, 0], heading_deg: 10, size_m: [1.5, 1.0, 0.5], albedo: 0.6}
viewpoints:
  - {name: hover, position_ned_m: [0, 0, -10], attitude_deg: [0, 0, 0], camera_pitch_deg: -60}
)";

class StereoTool : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    Write("lot.yaml", kStereoWorld);
  }
};

TEST_F(StereoTool, RangesARenderedPair) {
  ASSERT_EQ(Tool("palace_render --world " + Path("lot.yaml") + " -o " + Path("r")).exit_code, 0);
  const ToolRun r = Tool("palace_stereo --left " + Path("r/left.png") + " --right " +
                         Path("r/right.png") + " --left-model " + Path("r/left.cahvor") +
                         " --right-model " + Path("r/right.cahvor") + " -o " + Path("s"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(Path("s/stats.json"));
  const auto stats = nlohmann::json::parse(in);
  EXPECT_GT(stats["density"].get<double>(), 0.8);
  EXPECT_GT(stats["total_ms"].get<double>(), 0.0);
  for (const char* key : {"pyramid", "prefilter", "rectify", "disparity", "refine", "range"})
    EXPECT_TRUE(stats["timing_ms"].contains(key)) << key;
  auto range = palace::ReadPfm(Path("s/range.pfm"));
  ASSERT_TRUE(range) << range.error().message;
  auto disparity = palace::ReadPfm(Path("s/disparity.pfm"));
  ASSERT_TRUE(disparity);
  // Range and disparity are holes together, and range falls as disparity grows (z = f b / d).
  int both = 0;
  for (int y = 100; y < 480; y += 20) {
    const float d = disparity->at(320, y), rr = range->at(320, y);
    EXPECT_EQ(std::isnan(d), std::isnan(rr));
    if (!std::isnan(d)) ++both;
  }
  EXPECT_GT(both, 10);
  EXPECT_LT(range->at(320, 470), range->at(320, 100));
  for (const char* f : {"disparity.png", "range.ply", "left_rect.cahvor", "right_rect.cahvor"})
    EXPECT_TRUE(palace::test::fs::exists(Path(std::string("s/") + f))) << f;
  // The rectified-pair mode on the rectified images needs no models.
  const ToolRun rect = Tool("palace_stereo --rectified --left " + Path("r/left.png") + " --right " +
                            Path("r/right.png") + " --max-disparity 64 -o " + Path("t"));
  EXPECT_EQ(rect.exit_code, 0) << rect.output;
  EXPECT_TRUE(palace::test::fs::exists(Path("t/disparity.pfm")));
  EXPECT_EQ(stats["paths"].get<int>(), 5);
  EXPECT_DOUBLE_EQ(stats["refine_max_sigma_px"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(stats["refine_max_sigma_far_px"].get<double>(), 0.05);
  EXPECT_EQ(stats["palace_build"].get<std::string>().rfind("palace ", 0), 0u);
  // Three semi-global paths, recorded in stats.json.
  const ToolRun three = Tool("palace_stereo --rectified --left " + Path("r/left.png") +
                             " --right " + Path("r/right.png") + " --paths 3 -o " + Path("p3"));
  ASSERT_EQ(three.exit_code, 0) << three.output;
  std::ifstream in3(Path("p3/stats.json"));
  EXPECT_EQ(nlohmann::json::parse(in3)["paths"].get<int>(), 3);
  // The refinement's limits from the command line, recorded.
  const ToolRun limits = Tool(
      "palace_stereo --rectified --left " + Path("r/left.png") + " --right " + Path("r/right.png") +
      " --refine-max-sigma 0.2 --refine-max-sigma-far 0.03 -o " + Path("lim"));
  ASSERT_EQ(limits.exit_code, 0) << limits.output;
  std::ifstream in_lim(Path("lim/stats.json"));
  const auto lim = nlohmann::json::parse(in_lim);
  EXPECT_DOUBLE_EQ(lim["refine_max_sigma_px"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(lim["refine_max_sigma_far_px"].get<double>(), 0.03);
}

TEST_F(StereoTool, BadInputIsNamed) {
  const ToolRun help = Tool("palace_stereo --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--max-disparity N"), std::string::npos);
  EXPECT_EQ(Tool("palace_stereo --left a.png --right b.png -o " + Path("x")).exit_code, 2);
  cv::imwrite(Path("a.png"), cv::Mat(100, 120, CV_8UC1, cv::Scalar(5)));
  cv::imwrite(Path("b.png"), cv::Mat(100, 110, CV_8UC1, cv::Scalar(5)));
  const ToolRun size = Tool("palace_stereo --rectified --left " + Path("a.png") + " --right " +
                            Path("b.png") + " -o " + Path("x"));
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_NE(size.output.find("differ in size"), std::string::npos) << size.output;
  const ToolRun missing = Tool("palace_stereo --rectified --left " + Path("none.png") +
                               " --right " + Path("b.png") + " -o " + Path("x"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("none.png"), std::string::npos);
  const ToolRun bad_d = Tool("palace_stereo --rectified --left " + Path("a.png") + " --right " +
                             Path("a.png") + " --max-disparity 100 -o " + Path("x"));
  EXPECT_EQ(bad_d.exit_code, 2);
  EXPECT_NE(bad_d.output.find("multiple of 16"), std::string::npos);
  const ToolRun bad_paths = Tool("palace_stereo --rectified --left " + Path("a.png") + " --right " +
                                 Path("a.png") + " --paths 4 -o " + Path("x"));
  EXPECT_EQ(bad_paths.exit_code, 2);
  EXPECT_NE(bad_paths.output.find("paths must be 3 or 5, got 4"), std::string::npos)
      << bad_paths.output;
  const ToolRun bad_refine =
      Tool("palace_stereo --rectified --left " + Path("a.png") + " --right " + Path("a.png") +
           " --refine-window 8 -o " + Path("x"));
  EXPECT_EQ(bad_refine.exit_code, 2);
  EXPECT_NE(bad_refine.output.find("odd"), std::string::npos) << bad_refine.output;
  // Models of another size than the images.
  Write("l.cahvor", "Dimensions = 640 480\nC = 0 0 0\nA = 0 0 1\nH = 500 0 320\nV = 0 500 240\n");
  Write("r.cahvor", "Dimensions = 640 480\nC = 1 0 0\nA = 0 0 1\nH = 500 0 320\nV = 0 500 240\n");
  const ToolRun model = Tool("palace_stereo --left " + Path("a.png") + " --right " + Path("a.png") +
                             " --left-model " + Path("l.cahvor") + " --right-model " +
                             Path("r.cahvor") + " -o " + Path("x"));
  EXPECT_EQ(model.exit_code, 1);
  EXPECT_NE(model.output.find("120x100, its model 640x480"), std::string::npos) << model.output;
  // A stacked pair cannot be rectified.
  Write("r.cahvor", "Dimensions = 640 480\nC = 0 1 0\nA = 0 0 1\nH = 500 0 320\nV = 0 500 240\n");
  const ToolRun stacked = Tool("palace_stereo --left " + Path("a.png") + " --right " +
                               Path("a.png") + " --left-model " + Path("l.cahvor") +
                               " --right-model " + Path("r.cahvor") + " -o " + Path("x"));
  EXPECT_EQ(stacked.exit_code, 1);
  EXPECT_NE(stacked.output.find("cannot rectify"), std::string::npos) << stacked.output;
}

}  // namespace
