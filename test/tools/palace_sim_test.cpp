// palace_sim and palace_fly from the command line: the summary's contract, determinism alone on
// memq://, and bad input (exit 2 with the reason). Nothing here opens a network socket: the
// udpm runs are flight.udpm_loopback_namespace's.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
using json = nlohmann::json;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using PalaceSim = CliTest;

TEST_F(PalaceSim, AloneOnMemqItHoldsItsStartAndRepeatsByteForByte) {
  const std::string common =
      "palace_sim -q --duration 3 --image-size 320x240 --turbulence light --seed 7 --start "
      "5,-3,-12,90";
  const ToolRun a = Tool(common + " --truth-log " + Path("a.csv") + " --summary " + Path("a.json"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const ToolRun b = Tool(common + " --truth-log " + Path("b.csv"));
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string ta = ReadText(Path("a.csv")), tb = ReadText(Path("b.csv"));
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 302);  // header, steps 0 .. 300
  EXPECT_TRUE(ta == tb) << "two runs of one seed differ";
  const json s = json::parse(ReadText(Path("a.json")));
  for (const char* key : {"steps", "sim_s", "wall_s", "realtime_factor", "frames", "time_split_s",
                          "final_p_inertial_m", "mode", "rejected_requests", "pacing", "lcm"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["lcm"], "memq://");
  EXPECT_EQ(s["pacing"], "lockstep");
  EXPECT_EQ(s["steps"], 300);
  EXPECT_EQ(s["frames"], 30);
  EXPECT_EQ(s["mode"], "hold");
  const auto& p = s["final_p_inertial_m"];
  EXPECT_NEAR(p[0].get<double>(), 5, 1.5);
  EXPECT_NEAR(p[1].get<double>(), -3, 1.5);
  EXPECT_NEAR(p[2].get<double>(), -12, 1.5);
  // Another seed, another run.
  const ToolRun c = Tool(
      "palace_sim -q --duration 3 --image-size 320x240 --turbulence light "
      "--seed 8 --start 5,-3,-12,90 --truth-log " +
      Path("c.csv"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(ta, ReadText(Path("c.csv")));
}

TEST_F(PalaceSim, OnTheGroundByDefault) {
  const ToolRun r = Tool("palace_sim -q --duration 1 --camera-rate 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = json::parse(r.output);
  EXPECT_EQ(s["mode"], "on_ground");
  EXPECT_EQ(s["frames"], 0);
}

TEST_F(PalaceSim, BadInputIsRefusedWithTheReason) {
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"--world " + Path("none.yaml"), "none.yaml"},
      {"--start 0,0,5,0", "below the ground"},
      {"--start 0,0,nan,0", "not a finite number"},
      {"--start 1e6,0,-10,0", "off the world"},
      {"--start 1,2,3", "N,E,D,YAW"},
      {"--latency bogus=5", "unknown channel 'bogus'"},
      {"--latency images=-3", "images"},
      {"--turbulence hurricane", "hurricane"},
      {"--lcm udpm://239.255.76.67:7667", "ttl=0"},
      {"--image-size 300x300", "4:3"},
      {"--image-encoding webp", "webp"},
      {"--gps-rate 7", "gps period"},
      {"--duration 0", "needs --realtime"},
      {"--lockstep --realtime", "one of"},
      {"--bogus", "unknown option"},
  };
  for (const Case& c : cases) {
    const ToolRun r = Tool("palace_sim -q --camera-rate 0 " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.rfind("palace_sim: ", 0), 0u) << c.args << ": " << r.output;
  }
}

TEST_F(PalaceSim, FlyRefusesBadPlansAndBusesBeforeOpeningAnything) {
  Write("bad.csv", "north_m,east_m,down_m\n10,0,-12\n10,x,-12\n");
  Write("good.csv", "10,0,-12\n");
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"--plan " + Path("none.csv") + " --lcm udpm://239.255.76.67:7667?ttl=0", "none.csv"},
      {"--plan " + Path("bad.csv") + " --lcm udpm://239.255.76.67:7667?ttl=0", "line 3"},
      {"--plan " + Path("good.csv") + " --lcm memq://", "private to one process"},
      {"--plan " + Path("good.csv") + " --lcm udpm://239.255.76.67:7667?ttl=1", "ttl=0"},
      {"--plan " + Path("good.csv"), "--lcm"},
      {"--lcm udpm://239.255.76.67:7667?ttl=0", "--plan"},
  };
  for (const Case& c : cases) {
    const ToolRun r = Tool("palace_fly -q " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << ": " << r.output;
  }
  EXPECT_EQ(Tool("palace_fly --help").exit_code, 0);
  EXPECT_EQ(Tool("palace_sim --help").exit_code, 0);
}

}  // namespace
