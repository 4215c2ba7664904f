// The command-line tools on bad input: a clear message naming the input, a non-zero exit,
// never a crash.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
namespace fs = std::filesystem;

constexpr const char* kGoodCahvor =
    "Dimensions = 640 480\nC = 0 0 0\nA = 0 0 1\nH = 500 0 320\nV = 0 500 240\n"
    "O = 0 0 1\nR = 0 -0.1 0\n";

// Every tool names the sources it was built from, the same string its JSON records carry as
// palace_build, and exits 0 (--version wins over any other argument).
TEST_F(CliTest, EveryToolAnswersVersion) {
  for (const char* tool : {"palace_cmod", "palace_calibrate", "palace_world", "palace_render",
                           "palace_trajectory", "palace_stereo", "palace_slad", "palace_campaign",
                           "palace_track", "palace_sim", "palace_fly", "palace_gcs",
                           "palace_rangefinder", "palace_camera", "palace_log", "palace_mission"}) {
    const ToolRun r = Tool(std::string(tool) + " --version");
    EXPECT_EQ(r.exit_code, 0) << tool << ": " << r.output;
    EXPECT_EQ(r.output.rfind(std::string(tool) + " (palace ", 0), 0u) << r.output;
    const ToolRun with_others = Tool(std::string(tool) + " slad --bogus --version");
    EXPECT_EQ(with_others.exit_code, 0) << tool << ": " << with_others.output;
  }
}

// The benches (tools/bench, built with PALACE_BUILD_BENCHMARKS) answer --version the same way,
// so a timing names its commit; the Google Benchmark ones keep that library's --help. (A build
// without benchmarks has no such test rather than a skipped one.)
#ifdef PALACE_BENCHMARKS_BUILT
TEST_F(CliTest, EveryBenchAnswersVersion) {
  for (const char* bench :
       {"palace_bench_camera", "palace_bench_stereo", "palace_bench_slad", "palace_bench_render",
        "palace_bench_track", "palace_bench_image_transport", "palace_bench_sim"}) {
    const ToolRun r = Tool(std::string("bench/") + bench + " --version");
    EXPECT_EQ(r.exit_code, 0) << bench << ": " << r.output;
    EXPECT_EQ(r.output.rfind(std::string(bench) + " (palace ", 0), 0u) << r.output;
    const ToolRun help = Tool(std::string("bench/") + bench + " --help");
    EXPECT_EQ(help.exit_code, 0) << bench << ": " << help.output;
    const bool google_benchmark = std::string(bench) != "palace_bench_stereo" &&
                                  std::string(bench) != "palace_bench_image_transport" &&
                                  std::string(bench) != "palace_bench_sim";
    EXPECT_NE(help.output.find(google_benchmark ? "--benchmark_filter" : "usage: palace_bench"),
              std::string::npos)
        << bench << ": " << help.output;
  }
}
#endif

TEST_F(CliTest, CmodUsageErrors) {
  EXPECT_EQ(Tool("palace_cmod").exit_code, 2);
  const ToolRun help = Tool("palace_cmod --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("unproject MODEL"), std::string::npos);
  const ToolRun unknown = Tool("palace_cmod frobnicate x.cahvor");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown command 'frobnicate'"), std::string::npos);
}

TEST_F(CliTest, CmodMalformedModelNamesFileAndLine) {
  Write("bad.cahvor", "C = 0 0 0\nA = 0 0 1\nH = 500 0\nV = 0 500 240\n");
  const ToolRun r = Tool("palace_cmod info " + Path("bad.cahvor"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad.cahvor: line 3: 'H' needs 3"), std::string::npos) << r.output;
  const ToolRun missing = Tool("palace_cmod info " + Path("absent.cahvor"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("absent.cahvor"), std::string::npos);
}

TEST_F(CliTest, CmodProjectUnprojectAndConvert) {
  Write("m.cahvor", kGoodCahvor);
  const ToolRun p = Tool("palace_cmod project " + Path("m.cahvor"), "0 0 5\n# note\n0 0 -1\n");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_EQ(p.output, "320 240\n# note\nnan nan\n");
  const ToolRun u = Tool("palace_cmod unproject " + Path("m.cahvor"), "320 240\n");
  ASSERT_EQ(u.exit_code, 0);
  EXPECT_EQ(u.output, "0 0 1\n");
  const ToolRun bad = Tool("palace_cmod project " + Path("m.cahvor"), "1 2\n");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("stdin line 1"), std::string::npos);
  ASSERT_EQ(Tool("palace_cmod convert " + Path("m.cahvor") + " " + Path("m.yaml")).exit_code, 0);
  const ToolRun from_yaml = Tool("palace_cmod project " + Path("m.yaml"), "0.5 0.2 5\n");
  const ToolRun from_cahvor = Tool("palace_cmod project " + Path("m.cahvor"), "0.5 0.2 5\n");
  EXPECT_EQ(from_yaml.output, from_cahvor.output);
  const ToolRun to_cahv = Tool("palace_cmod convert " + Path("m.cahvor") + " " + Path("m.cahv"));
  EXPECT_EQ(to_cahv.exit_code, 1);
  EXPECT_NE(to_cahv.output.find("distortion moves pixels"), std::string::npos);
  EXPECT_EQ(Tool("palace_cmod convert " + Path("m.cahvor") + " " + Path("m.png")).exit_code, 2);
}

TEST_F(CliTest, CalibrateUsageErrors) {
  EXPECT_EQ(Tool("palace_calibrate --help").exit_code, 0);
  EXPECT_EQ(Tool("palace_calibrate").exit_code, 2);
  const ToolRun bad_board =
      Tool("palace_calibrate --board dots:10:0.05 --left 'a*' --right 'b*' -o " + Path("o"));
  EXPECT_EQ(bad_board.exit_code, 2);
  EXPECT_NE(bad_board.output.find("dots:10:0.05"), std::string::npos) << bad_board.output;
  EXPECT_EQ(Tool("palace_calibrate --board dots:10x7:0.05 --bogus").exit_code, 2);
}

TEST_F(CliTest, CalibrateBadImageSets) {
  const std::string board = "--board dots:10x7:0.04 ";
  // No file matches.
  ToolRun r = Tool("palace_calibrate " + board + "--left '" + Path("nope*.png") + "' --right '" +
                   Path("nope*.png") + "' -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("matches no file"), std::string::npos);
  // Mismatched counts.
  const cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(128));
  for (const char* name : {"left_0.png", "left_1.png", "right_0.png"}) {
    ASSERT_TRUE(cv::imwrite(Path(name), grey));
  }
  r = Tool("palace_calibrate " + board + "--left '" + Path("left_*.png") + "' --right '" +
           Path("right_*.png") + "' -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("mismatched image sets: 2 left images but 1 right"), std::string::npos)
      << r.output;
  // An unreadable image.
  Write("right_1.png", "this is not a PNG");
  r = Tool("palace_calibrate " + board + "--left '" + Path("left_*.png") + "' --right '" +
           Path("right_*.png") + "' -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("right_1.png: not an image palace reads"), std::string::npos) << r.output;
  // Images of different sizes.
  ASSERT_TRUE(cv::imwrite(Path("right_1.png"), cv::Mat(240, 320, CV_8UC1, cv::Scalar(128))));
  r = Tool("palace_calibrate " + board + "--left '" + Path("left_*.png") + "' --right '" +
           Path("right_*.png") + "' -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("all images must have one size"), std::string::npos) << r.output;
  // Boards found nowhere: warnings per image, then a clear failure.
  ASSERT_TRUE(cv::imwrite(Path("right_1.png"), grey));
  r = Tool("palace_calibrate " + board + "--left '" + Path("left_*.png") + "' --right '" +
           Path("right_*.png") + "' -o " + Path("out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("board not found, skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("both images of 0 view(s); at least 3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("out/left.cahvor")));
}

}  // namespace

// Smaller hardening items, each as a user met it: clear help, errors that name the input, the
// right exit status.
TEST_F(CliTest, HardeningSmallerItems) {
  // --help describes the default matcher.
  const ToolRun help = Tool("palace_stereo --help");
  EXPECT_NE(help.output.find("semi-global"), std::string::npos) << help.output;
  EXPECT_EQ(help.output.find("block-matching disparity"), std::string::npos) << help.output;
  // A folder given as a model file says so.
  fs::create_directories(m_dir / "model.cahvor");
  const ToolRun folder = Tool("palace_cmod info " + Path("model.cahvor"));
  EXPECT_EQ(folder.exit_code, 1);
  EXPECT_NE(folder.output.find("model.cahvor: is a directory, not a camera model file"),
            std::string::npos)
      << folder.output;
  // The world's size bound is named as an upper bound.
  Write("big.yaml", "name: w\nground: {size_m: [1e7, 1e7]}\n");
  const ToolRun big = Tool("palace_world check " + Path("big.yaml"));
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_NE(big.output.find("ground.size_m must be at most 1e+06 m, got 1e+07"), std::string::npos)
      << big.output;
  // A stats file that is not there is bad input (1), not a bad command line (2).
  Write("m.cahvor", kGoodCahvor);
  const ToolRun stats = Tool("palace_slad --range " + Path("none.pfm") + " --model " +
                             Path("m.cahvor") + " --attitude 0,0,0 --camera-pitch -60 " +
                             "--stereo-stats " + Path("missing.json") + " -o " + Path("o"));
  EXPECT_EQ(stats.exit_code, 1) << stats.output;
  EXPECT_NE(stats.output.find("missing.json: no such file"), std::string::npos) << stats.output;
  // The merge's messages carry one "merge:".
  const ToolRun merge = Tool("palace_campaign merge " + Path("no_shard") + " -o " + Path("m"));
  EXPECT_EQ(merge.exit_code, 1);
  EXPECT_EQ(merge.output.find("merge: merge:"), std::string::npos) << merge.output;
  // A pose far off the world is refused, not rendered black.
  const ToolRun pose = Tool("palace_render --pose 1e308,0,-12,0,0,0 -o " + Path("r"));
  EXPECT_EQ(pose.exit_code, 1);
  EXPECT_NE(pose.output.find("too far from the world's ground"), std::string::npos) << pose.output;
  EXPECT_FALSE(fs::exists(m_dir / "r/left.png"));
}
