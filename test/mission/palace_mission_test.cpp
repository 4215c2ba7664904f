// palace_mission as a user meets it: bad command lines exit 2 naming the problem; --simulate
// flies the bundled mission and writes its report (the main job's last step).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/tool_run.hpp"

namespace palace::mission {
namespace {

namespace fs = std::filesystem;
using test::Tool;
using test::ToolRun;

class MissionCli : public test::CliTest {};

TEST_F(MissionCli, BadCommandLinesExitTwoNamingTheProblem) {
  const ToolRun none = Tool("palace_mission");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("give one of --simulate, --lcm URL and --replay LOG"),
            std::string::npos)
      << none.output;
  const ToolRun no_out = Tool("palace_mission --simulate");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.output.find("-o DIR"), std::string::npos) << no_out.output;
  Write("bad.yaml", "waypoints:\n  - {ne_m: [0, 0], height_m: 15}\n");
  const ToolRun bad =
      Tool("palace_mission --simulate -o " + Path("o") + " --mission " + Path("bad.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("land: true"), std::string::npos) << bad.output;
  const ToolRun memq = Tool("palace_mission --lcm memq://");
  EXPECT_EQ(memq.exit_code, 2);
  EXPECT_NE(memq.output.find("memq"), std::string::npos) << memq.output;
  const ToolRun size = Tool("palace_mission --simulate -o " + Path("o") + " --image-size 300");
  EXPECT_EQ(size.exit_code, 2);
  EXPECT_NE(size.output.find("--image-size"), std::string::npos) << size.output;
  EXPECT_EQ(Tool("palace_mission --help").exit_code, 0);
}

TEST_F(MissionCli, SimulateFliesTheBundledMissionAndWritesItsReport) {
  const ToolRun r = Tool("palace_mission --simulate -q -o " + Path("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(Path("out/mission_report.json"));
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_TRUE(j["landed"].get<bool>());
  EXPECT_FALSE(j["touchdown"]["hazard"].get<bool>());
  EXPECT_LT(j["touchdown_error_m"].get<double>(), 0.3);
  EXPECT_EQ(j["cycle"]["missed_deadlines"].get<int>(), 0);
  EXPECT_GT(j["mpe"]["estimates"].get<int>(), 50);
  for (const char* key : {"phases", "events", "slad_decisions", "site_inertial_m", "end_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(fs::file_size(Path("out/mission_report.png")), 10'000u);
}

}  // namespace
}  // namespace palace::mission
