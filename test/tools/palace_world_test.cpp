// palace_world: exit codes, messages that name the input, and files its own check accepts.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/tool_run.hpp"

namespace {

using palace::test::Tool;
using WorldToolRun = palace::test::ToolRun;
using PalaceWorldTool = palace::test::CliTest;

WorldToolRun PalaceWorld(const std::string& args) {
  return Tool("palace_world " + args);
}

bool Has(const WorldToolRun& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

TEST_F(PalaceWorldTool, HelpAndUsageErrors) {
  const WorldToolRun help = PalaceWorld("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(Has(help, "generate [options] -o FILE")) << help.output;
  for (const char* command : {"generate", "thesis", "check"}) {
    const WorldToolRun r = PalaceWorld(std::string(command) + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_TRUE(Has(r, std::string("usage: palace_world ") + command)) << r.output;
  }
  EXPECT_EQ(PalaceWorld("").exit_code, 2);
  const WorldToolRun unknown = PalaceWorld("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(Has(unknown, "unknown command 'frobnicate'"));
}

TEST_F(PalaceWorldTool, BadGenerateOptionsExit2NamingTheOption) {
  const std::string out = " -o " + Path("lot.yaml");
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {Case{"--bogus 1" + out, "unknown option '--bogus'"},
                        Case{out.substr(1) + " --seed", "--seed needs a value"},
                        Case{"--seed -3" + out, "--seed needs an integer"},
                        Case{"--spacing-m wide" + out, "--spacing-m needs a finite number"},
                        Case{"--spacing-m 2 --spacing-pct 90" + out, "not both"},
                        Case{"--safe-areas 9" + out, "safe_areas: must be in [0, 6], got 9"},
                        Case{"--lighting 2" + out, "lighting_level: must be in [0, 1]"},
                        Case{"--safe-diameter-m 1" + out, "safe_area_diameter_m"},
                        Case{"--seed 3", "missing -o FILE"}}) {
    const WorldToolRun r = PalaceWorld("generate " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_TRUE(Has(r, c.message)) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line: " << r.output;
  }
  EXPECT_FALSE(palace::test::fs::exists(Path("lot.yaml")));
}

TEST_F(PalaceWorldTool, GenerateWritesAFileThatCheckAccepts) {
  const WorldToolRun gen = PalaceWorld(
      "generate --seed 5 --safe-areas 2 --spacing-pct 110 --field-m 40 --lighting 0.6 -o " +
      Path("lot.yaml"));
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  EXPECT_TRUE(Has(gen, "\"seed\": 5")) << gen.output;
  EXPECT_TRUE(Has(gen, "\"largest_gap_m\": 3.3")) << gen.output;
  EXPECT_TRUE(Has(gen, "\"center_ne_m\"")) << gen.output;
  EXPECT_TRUE(Has(gen, "\"cars\"")) << gen.output;
  std::ifstream in(Path("lot.yaml"));
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first,
            "# made by: palace_world generate --seed 5 --safe-areas 2 --spacing-pct 110 "
            "--field-m 40 --lighting 0.6 -o lot.yaml");
  const WorldToolRun check = PalaceWorld("check " + Path("lot.yaml"));
  ASSERT_EQ(check.exit_code, 0) << check.output;
  EXPECT_TRUE(Has(check, "\"lighting_level\": 0.6")) << check.output;
  EXPECT_TRUE(Has(check, "\"nominal\"")) << check.output;
  // Same seed, same file.
  ASSERT_EQ(PalaceWorld("generate --seed 5 --safe-areas 2 --spacing-pct 110 --field-m 40 "
                        "--lighting 0.6 -o " +
                        Path("again.yaml"))
                .exit_code,
            0);
  std::stringstream a, b;
  a << std::ifstream(Path("lot.yaml")).rdbuf();
  b << std::ifstream(Path("again.yaml")).rdbuf();
  EXPECT_EQ(a.str().substr(a.str().find('\n')), b.str().substr(b.str().find('\n')));
}

// generate --texture: the lot's ground takes the photograph (the shared aerial frame, read in
// place), which check accepts; a missing file is named.
TEST_F(PalaceWorldTool, SharedDataGenerateTakesAGroundPhotograph) {
  const std::string aero =
      std::string(PALACE_SHARED_DATA_DIR) + "/track/opencv_aero_pair/aero3.jpg";
  const WorldToolRun gen = PalaceWorld("generate --seed 5 --field-m 40 --texture " + aero +
                                       " --texture-m-per-px 0.01 -o " + Path("photo.yaml"));
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  std::stringstream text;
  text << std::ifstream(Path("photo.yaml")).rdbuf();
  EXPECT_NE(
      text.str().find("texture_image: " + std::filesystem::path(aero).lexically_normal().string()),
      std::string::npos)
      << text.str().substr(0, 400);
  EXPECT_NE(text.str().find("texture_m_per_px: 0.01"), std::string::npos);
  EXPECT_EQ(PalaceWorld("check " + Path("photo.yaml")).exit_code, 0);
  const WorldToolRun missing =
      PalaceWorld("generate --texture " + Path("none.png") + " -o " + Path("x.yaml"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(Has(missing, "none.png: no such image file")) << missing.output;
}

TEST_F(PalaceWorldTool, ThesisScenesListAndWrite) {
  const WorldToolRun list = PalaceWorld("thesis --list");
  ASSERT_EQ(list.exit_code, 0);
  for (const char* name : {"fig2_6", "fig4_4", "fig4_11", "fig4_13", "fig4_14"})
    EXPECT_TRUE(Has(list, name)) << list.output;
  ASSERT_EQ(PalaceWorld("thesis fig4_4 -o " + Path("f.yaml")).exit_code, 0);
  EXPECT_EQ(PalaceWorld("check " + Path("f.yaml")).exit_code, 0);
  const WorldToolRun bad = PalaceWorld("thesis fig9_9 -o " + Path("g.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(Has(bad, "unknown thesis scene 'fig9_9'")) << bad.output;
  EXPECT_EQ(PalaceWorld("thesis fig4_4").exit_code, 2);
}

TEST_F(PalaceWorldTool, CheckRefusesABadFileNamingTheField) {
  std::ofstream(Path("bad.yaml")) << "name: bad\nviewpoints:\n"
                                     "  - {name: low, position_ned_m: [0, 0, 3]}\n";
  const WorldToolRun r = PalaceWorld("check " + Path("bad.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Has(r, "bad.yaml: viewpoints[0].position_ned_m: D must be < 0")) << r.output;
  std::ofstream(Path("typo.yaml")) << "cars:\n  - {center_ne_m: [0, 0], colour: red}\n";
  const WorldToolRun typo = PalaceWorld("check " + Path("typo.yaml"));
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_TRUE(Has(typo, "cars[0].colour: unknown field")) << typo.output;
  const WorldToolRun missing = PalaceWorld("check " + Path("absent.yaml"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(Has(missing, "absent.yaml")) << missing.output;
  EXPECT_EQ(PalaceWorld("check").exit_code, 2);
}

}  // namespace
