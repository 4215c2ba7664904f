// palace_calibrate refuses a result nobody should fly with, and writes only models its own
// reader reads back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
namespace fs = std::filesystem;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// A user's case: left views of some exposures, right views of others. The solver converges
// on nonsense (rms ~15 px, fx under a pixel, a baseline of tens of metres).
TEST_F(CliTest, CalibrateRefusesViewsOfDifferentExposures) {
  ASSERT_EQ(Tool("palace_render_board -o " + Path("b") + " --views 12 --corner-views 0 --seed 1")
                .exit_code,
            0);
  fs::create_directories(m_dir / "L");
  fs::create_directories(m_dir / "R");
  for (int i = 0; i < 6; ++i) {
    auto name = [](const char* side, int k) {
      return std::string(side) + (k < 10 ? "_0" : "_") + std::to_string(k) + ".png";
    };
    fs::copy_file(m_dir / "b" / name("left", i), m_dir / "L" / name("left", i));
    fs::copy_file(m_dir / "b" / name("right", i + 6), m_dir / "R" / name("right", i + 6));
  }
  // A good calibration already in the folder must survive the failed one.
  const std::string board = "palace_calibrate -q --board dots:10x7:0.04 ";
  const ToolRun good = Tool(board + "--left '" + Path("b/left_*.png") + "' --right '" +
                            Path("b/right_*.png") + "' -o " + Path("out"));
  ASSERT_EQ(good.exit_code, 0) << good.output;
  EXPECT_TRUE(ReadJson(m_dir / "out/report.json")["plausible"].get<bool>());
  EXPECT_TRUE(ReadJson(m_dir / "out/report.json")["implausible"].empty());
  const auto good_model = fs::last_write_time(m_dir / "out/right.cahvor");
  EXPECT_EQ(good.output.find("Logging before"), std::string::npos) << good.output;

  const ToolRun bad = Tool(board + "--left '" + Path("L/*.png") + "' --right '" + Path("R/*.png") +
                           "' -o " + Path("out"));
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("the calibration is implausible, no model written"), std::string::npos)
      << bad.output;
  EXPECT_NE(bad.output.find("rms"), std::string::npos) << bad.output;
  for (const char* noise : {"Logging before", "trust_region_minimizer", "[ WARN"})
    EXPECT_EQ(bad.output.find(noise), std::string::npos) << bad.output;
  const nlohmann::json report = ReadJson(m_dir / "out/report.json");
  EXPECT_FALSE(report["plausible"].get<bool>());
  EXPECT_GE(report["implausible"].size(), 1u);
  EXPECT_EQ(fs::last_write_time(m_dir / "out/right.cahvor"), good_model);
  // The models left in the folder are still the good run's, and readable.
  EXPECT_EQ(Tool("palace_cmod info " + Path("out/right.cahvor")).exit_code, 0);

  // A limit of the user's own: the good set's rms is far above 1e-4 px.
  const ToolRun strict = Tool(board + "--max-rms 1e-4 --left '" + Path("b/left_*.png") +
                              "' --right '" + Path("b/right_*.png") + "' -o " + Path("strict"));
  EXPECT_EQ(strict.exit_code, 1) << strict.output;
  EXPECT_FALSE(fs::exists(m_dir / "strict/left.cahvor"));
  EXPECT_EQ(Tool(board + "--max-rms nan --left x --right y -o z").exit_code, 2);
}

}  // namespace
