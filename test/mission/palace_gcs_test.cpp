// palace_gcs end to end on LCM log files (file://, no network): a signed command it writes
// verifies with the operator's key, and status reads a mission_status_t; usage errors exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <lcm/lcm-cpp.hpp>

#include "palace/heading_fuzzy_t.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "support/tool_run.hpp"

namespace palace::mission {
namespace {

using test::Tool;
using test::ToolRun;

class MissionGcsCli : public test::CliTest {
 protected:
  // The events of one channel in an LCM log.
  static std::vector<std::vector<std::uint8_t>> Events(const std::string& log,
                                                       const std::string& channel) {
    std::vector<std::vector<std::uint8_t>> out;
    lcm::LogFile f(log, "r");
    EXPECT_TRUE(f.good()) << log;
    if (!f.good()) return out;
    while (const lcm::LogEvent* e = f.readNextEvent()) {
      if (e->channel != channel) continue;
      const auto* p = static_cast<const std::uint8_t*>(e->data);
      out.emplace_back(p, p + e->datalen);
    }
    return out;
  }
};

TEST_F(MissionGcsCli, UsageErrorsExitTwoAndEveryCommandHasHelp) {
  EXPECT_EQ(Tool("palace_gcs").exit_code, 2);
  const ToolRun unknown = Tool("palace_gcs frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown command 'frobnicate'"), std::string::npos);
  for (const char* c : {"mission", "begin", "abort", "heading", "status", "watch", "keygen"}) {
    const ToolRun help = Tool(std::string("palace_gcs ") + c + " --help");
    EXPECT_EQ(help.exit_code, 0) << c;
    EXPECT_NE(help.output.find("usage: palace_gcs"), std::string::npos) << c << help.output;
  }
  const ToolRun no_key = Tool("palace_gcs begin --lcm memq://");
  EXPECT_EQ(no_key.exit_code, 2);
  EXPECT_NE(no_key.output.find("--key FILE"), std::string::npos) << no_key.output;
  ASSERT_EQ(Tool("palace_gcs keygen " + Path("k")).exit_code, 0);
  const ToolRun memq = Tool("palace_gcs begin --lcm memq:// --key " + Path("k"));
  EXPECT_EQ(memq.exit_code, 2);
  EXPECT_NE(memq.output.find("memq"), std::string::npos) << memq.output;
  const ToolRun bad_key = Tool("palace_gcs abort --lcm memq:// --key " + Path("missing"));
  EXPECT_EQ(bad_key.exit_code, 1);
  EXPECT_NE(bad_key.output.find("key file " + Path("missing")), std::string::npos)
      << bad_key.output;
  EXPECT_EQ(Tool("palace_gcs keygen " + Path("k")).exit_code, 1);  // never overwritten
}

TEST_F(MissionGcsCli, ASignedCommandFromTheToolVerifiesWithTheKeyFile) {
  ASSERT_EQ(Tool("palace_gcs keygen " + Path("op.key")).exit_code, 0);
  const std::string log = Path("out.lcmlog");
  const ToolRun r = Tool("palace_gcs approve --utime 77 --key-id 3 --key " + Path("op.key") +
                         " --lcm file://" + log + "?mode=w");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto events = Events(log, "PALACE_MISSION_COMMAND");
  ASSERT_EQ(events.size(), 1u);
  palace::mission_command_t c;
  ASSERT_GE(c.decode(events[0].data(), 0, static_cast<int>(events[0].size())), 0);
  EXPECT_EQ(c.command, palace::mission_command_t::COMMAND_APPROVE_SITE);
  EXPECT_EQ(c.utime, 77);
  EXPECT_EQ(c.key_id, 3);
  auto key = LoadKey(Path("op.key"), 3);
  ASSERT_TRUE(key) << key.error().message;
  VerifierOptions o;
  o.clock = WallClockUs;
  CommandVerifier v(o);
  ASSERT_TRUE(v.AddKey(*key));
  const Status st = v.Verify(c);
  EXPECT_TRUE(st) << st.error().message;
  EXPECT_FALSE(v.Verify(c));  // replayed
}

TEST_F(MissionGcsCli, AMissionFileIsSentAsSignedWaypointsAndAutonomy) {
  ASSERT_EQ(Tool("palace_gcs keygen " + Path("op.key")).exit_code, 0);
  const std::string log = Path("mission.lcmlog");
  const ToolRun r = Tool("palace_gcs mission " + std::string(PALACE_SOURCE_DIR) +
                         "/data/missions/parking_lot.yaml --utime 1 --key " + Path("op.key") +
                         " --lcm file://" + log + "?mode=w");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto w_events = Events(log, "PALACE_MISSION_WAYPOINTS");
  const auto a_events = Events(log, "PALACE_AUTONOMY_LEVEL");
  ASSERT_EQ(w_events.size(), 1u);
  ASSERT_EQ(a_events.size(), 1u);
  palace::mission_waypoints_t w;
  ASSERT_GE(w.decode(w_events[0].data(), 0, static_cast<int>(w_events[0].size())), 0);
  palace::autonomy_level_t a;
  ASSERT_GE(a.decode(a_events[0].data(), 0, static_cast<int>(a_events[0].size())), 0);
  EXPECT_EQ(w.mode, palace::mission_waypoints_t::MODE_REPLACE);
  ASSERT_GT(w.num_waypoints, 1);
  EXPECT_EQ(w.waypoints.back().action, palace::waypoint_t::ACTION_LAND);
  auto key = LoadKey(Path("op.key"));
  ASSERT_TRUE(key);
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(*key));
  EXPECT_TRUE(v.Verify(w));
  EXPECT_TRUE(v.Verify(a));  // after the waypoints: a later timestamp
}

TEST_F(MissionGcsCli, HeadingVariablesAreSentSignedInRadiansAndBadOnesExitTwo) {
  ASSERT_EQ(Tool("palace_gcs keygen " + Path("op.key")).exit_code, 0);
  const std::string log = Path("heading.lcmlog");
  const ToolRun r = Tool(
      "palace_gcs heading --utime 9 --wind-from-deg 270 --wind-mps 4 "
      "--turbulence 0.5 --sun-elevation-deg 40 --sun-azimuth-deg 180 "
      "--weights 1,0.5,0.25 --key " +
      Path("op.key") + " --lcm file://" + log + "?mode=w");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto events = Events(log, "PALACE_HEADING_FUZZY_SET");
  ASSERT_EQ(events.size(), 1u);
  palace::heading_fuzzy_t h;
  ASSERT_GE(h.decode(events[0].data(), 0, static_cast<int>(events[0].size())), 0);
  EXPECT_EQ(h.utime, 9);
  EXPECT_NEAR(h.wind_from_rad, 1.5 * M_PI, 1e-12);
  EXPECT_EQ(h.wind_speed_mps, 4);
  EXPECT_EQ(h.turbulence, 0.5);
  EXPECT_NEAR(h.sun_azimuth_rad, M_PI, 1e-12);
  EXPECT_NEAR(h.sun_elevation_rad, 40 * M_PI / 180, 1e-12);
  EXPECT_EQ(h.weight_turbulence, 0.5);
  EXPECT_EQ(h.weight_sun, 0.25);
  EXPECT_FALSE(h.has_result);
  auto key = LoadKey(Path("op.key"));
  ASSERT_TRUE(key);
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(*key));
  EXPECT_TRUE(v.Verify(h));
  // Left out: not known (NaN).
  const std::string log2 = Path("heading2.lcmlog");
  ASSERT_EQ(Tool("palace_gcs heading --utime 9 --key " + Path("op.key") + " --lcm file://" + log2 +
                 "?mode=w")
                .exit_code,
            0);
  const auto events2 = Events(log2, "PALACE_HEADING_FUZZY_SET");
  ASSERT_EQ(events2.size(), 1u);
  ASSERT_GE(h.decode(events2[0].data(), 0, static_cast<int>(events2[0].size())), 0);
  EXPECT_TRUE(std::isnan(h.wind_from_rad));
  EXPECT_TRUE(std::isnan(h.sun_elevation_rad));
  const ToolRun bad = Tool("palace_gcs heading --utime 9 --weights 1,2 --key " + Path("op.key") +
                           " --lcm file://" + Path("x.lcmlog") + "?mode=w");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--weights"), std::string::npos) << bad.output;
  EXPECT_EQ(Tool("palace_gcs heading --utime 9 --turbulence 3 --key " + Path("op.key") +
                 " --lcm file://" + Path("y.lcmlog") + "?mode=w")
                .exit_code,
            2);
}

TEST_F(MissionGcsCli, StatusPrintsOneScreenOrJson) {
  const std::string log = Path("status.lcmlog");
  {
    lcm::LCM w("file://" + log + "?mode=w");
    ASSERT_TRUE(w.good());
    palace::mission_status_t s{};
    s.utime = 12'500'000;
    s.seq = 9;
    s.state = palace::mission_status_t::STATE_SEARCHING;
    s.current_waypoint_id = 3;
    s.height_above_ground_m = 11.96;
    s.text = "survey step 5: analysing";
    ASSERT_EQ(w.publish("PALACE_MISSION_STATUS", &s), 0);
  }
  const ToolRun screen = Tool("palace_gcs status --timeout 2 --lcm file://" + log + "?speed=0");
  ASSERT_EQ(screen.exit_code, 0) << screen.output;
  EXPECT_NE(screen.output.find("searching"), std::string::npos) << screen.output;
  EXPECT_NE(screen.output.find("12.0 m above ground"), std::string::npos) << screen.output;
  EXPECT_NE(screen.output.find("survey step 5: analysing"), std::string::npos) << screen.output;
  const ToolRun j = Tool("palace_gcs status --json --timeout 2 --lcm file://" + log + "?speed=0");
  ASSERT_EQ(j.exit_code, 0) << j.output;
  EXPECT_NE(j.output.find("\"state\": \"searching\""), std::string::npos) << j.output;
  EXPECT_NE(j.output.find("\"current_waypoint_id\": 3"), std::string::npos) << j.output;
  const ToolRun none =
      Tool("palace_gcs status --timeout 0.2 --lcm file://" + Path("empty.lcmlog") + "?mode=w");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("no PALACE_MISSION_STATUS"), std::string::npos) << none.output;
  EXPECT_EQ(Tool("palace_gcs watch --timeout 0.2 --lcm file://" + Path("empty2.lcmlog") + "?mode=w")
                .exit_code,
            1);
}

TEST_F(MissionGcsCli, WatchPrintsEveryStatusUntilTheLogEnds) {
  const std::string log = Path("watch.lcmlog");
  {
    lcm::LCM w("file://" + log + "?mode=w");
    ASSERT_TRUE(w.good());
    for (int i = 0; i < 3; ++i) {
      palace::mission_status_t s{};
      s.utime = 1'000'000 * i;
      s.seq = i;
      s.state = palace::mission_status_t::STATE_FLYING;
      s.current_waypoint_id = i;
      s.height_above_ground_m = std::nan("");
      s.text = "leg " + std::to_string(i);
      ASSERT_EQ(w.publish("PALACE_MISSION_STATUS", &s), 0);
    }
  }
  const ToolRun r = Tool("palace_gcs watch --json --timeout 10 --lcm file://" + log + "?speed=0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"text\":\"leg 0\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"text\":\"leg 2\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"height_above_ground_m\":null"), std::string::npos) << r.output;
  const ToolRun screens = Tool("palace_gcs watch --timeout 10 --lcm file://" + log + "?speed=0");
  ASSERT_EQ(screens.exit_code, 0) << screens.output;
  EXPECT_NE(screens.output.find("height     unknown"), std::string::npos) << screens.output;
}

}  // namespace
}  // namespace palace::mission
