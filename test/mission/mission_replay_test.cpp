// Record → replay: the bundled mission flown by palace_mission --simulate --log, then replayed
// by palace_mission --replay, gives the same outputs to the byte (but for the two wall-clock
// fields, mission_replay.hpp); a log with one input altered does not, and says where; a log cut
// short replays what it holds and says so; bad logs are errors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "palace/laser_range_t.hpp"
#include "support/tool_run.hpp"

namespace palace::mission {
namespace {

namespace fs = std::filesystem;
using test::Tool;
using test::ToolRun;

class MissionReplay : public test::CliTest {
 protected:
  nlohmann::json ReadJson(const std::string& name) const {
    std::ifstream in(Path(name));
    return nlohmann::json::parse(in, nullptr, false);
  }
  static const nlohmann::json& Channel(const nlohmann::json& report, const std::string& name) {
    for (const nlohmann::json& c : report["channels"])
      if (c["channel"] == name) return c;
    static const nlohmann::json kNone;
    return kNone;
  }
};

// Copies a log, adding 0.5 m to every laser range recorded after `from_us`; returns how many.
int AlterLaserRanges(const std::string& from, const std::string& to, std::int64_t from_us) {
  lcm::LogFile in(from, "r"), out(to, "w");
  int altered = 0;
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    lcm::LogEvent copy = *e;
    std::vector<std::uint8_t> bytes;
    palace::laser_range_t l;
    if (e->channel == "PALACE_LASER_RANGE" && e->timestamp > from_us &&
        l.decode(e->data, 0, e->datalen) >= 0 && l.valid) {
      l.range_m += 0.5;
      bytes.resize(static_cast<std::size_t>(l.getEncodedSize()));
      l.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      copy.data = bytes.data();
      copy.datalen = static_cast<std::int32_t>(bytes.size());
      ++altered;
    }
    out.writeEvent(&copy);
  }
  return altered;
}

// Copies a log without the n-th message on `channel` (a logger's loss); returns whether found.
bool DropMessage(const std::string& from, const std::string& to, const std::string& channel,
                 int n) {
  lcm::LogFile in(from, "r"), out(to, "w");
  int seen = 0;
  bool dropped = false;
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    if (e->channel == channel && seen++ == n) {
      dropped = true;
      continue;
    }
    lcm::LogEvent copy = *e;
    out.writeEvent(&copy);
  }
  return dropped;
}

TEST_F(MissionReplay, ARecordedMissionReplaysToTheSameOutputsAndAnAlteredOneDoesNot) {
  const std::string log = Path("mission.lcmlog");
  const ToolRun sim = Tool("palace_mission --simulate -q -o " + Path("sim") + " --log " + log);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  ASSERT_GT(fs::file_size(log), 1'000'000u);

  const ToolRun same = Tool("palace_mission --replay " + log + " -q -o " + Path("replay") +
                            " --replay-log " + Path("outputs.lcmlog"));
  ASSERT_EQ(same.exit_code, 0) << same.output;
  const nlohmann::json r = ReadJson("replay/replay.json");
  ASSERT_FALSE(r.is_discarded());
  EXPECT_TRUE(r["identical"].get<bool>());
  EXPECT_EQ(r["log_problem"], "");
  const nlohmann::json& estimates = Channel(r, "PALACE_POSITION_ESTIMATE");
  EXPECT_GT(estimates["recorded"].get<int>(), 50);
  EXPECT_EQ(estimates["identical"], estimates["recorded"]);
  EXPECT_EQ(estimates["replayed"], estimates["recorded"]);
  const nlohmann::json& slad = Channel(r, "PALACE_SLAD_RESULT");
  EXPECT_GE(slad["recorded"].get<int>(), 1);
  EXPECT_EQ(slad["identical"], slad["recorded"]);
  EXPECT_GT(r["cycles"].get<int>(), 500);
  // The replay's own outputs, as a log: every message compared above.
  lcm::LogFile outputs(Path("outputs.lcmlog"), "r");
  ASSERT_TRUE(outputs.good());
  int written = 0;
  while (outputs.readNextEvent() != nullptr)
    ++written;
  int replayed = 0;
  for (const nlohmann::json& c : r["channels"])
    replayed += c["replayed"].get<int>();
  EXPECT_EQ(written, replayed);

  // Half a metre more laser range on the vision descent: the estimates follow it.
  const std::string altered = Path("altered.lcmlog");
  ASSERT_GT(AlterLaserRanges(log, altered, 40'000'000), 10);
  const ToolRun differs = Tool("palace_mission --replay " + altered + " -q -o " + Path("alt"));
  EXPECT_EQ(differs.exit_code, 1) << differs.output;
  EXPECT_NE(differs.output.find("the replay differs from the log on"), std::string::npos)
      << differs.output;
  const nlohmann::json a = ReadJson("alt/replay.json");
  EXPECT_FALSE(a["identical"].get<bool>());
  EXPECT_GE(Channel(a, "PALACE_POSITION_ESTIMATE")["first_difference"].get<int>(), 0);

  EXPECT_TRUE(a["input_seq_gaps"].empty());

  // A lost input (the second waypoint's "achieved", as a logger on a busy udpm bus loses one):
  // named by its channel's seq gap, and the replay differs.
  const std::string lossy = Path("lossy.lcmlog");
  ASSERT_TRUE(DropMessage(log, lossy, "PALACE_WAYPOINT_ACHIEVED", 1));
  const ToolRun lost = Tool("palace_mission --replay " + lossy + " -q -o " + Path("lossy"));
  EXPECT_EQ(lost.exit_code, 1) << lost.output;
  EXPECT_NE(lost.output.find("the log misses inputs by their seq (1 PALACE_WAYPOINT_ACHIEVED)"),
            std::string::npos)
      << lost.output;
  EXPECT_EQ(ReadJson("lossy/replay.json")["input_seq_gaps"]["PALACE_WAYPOINT_ACHIEVED"], 1);
  EXPECT_TRUE(r["input_seq_gaps"].empty());

  // Cut short in the middle of an event: what is there replays, and the cut is named.
  const std::string cut = Path("cut.lcmlog");
  fs::copy_file(log, cut);
  fs::resize_file(cut, fs::file_size(log) / 2 + 3);
  const ToolRun part = Tool("palace_mission --replay " + cut + " -q -o " + Path("cut"));
  EXPECT_EQ(part.exit_code, 0) << part.output;
  EXPECT_NE(part.output.find("cut short or corrupt"), std::string::npos) << part.output;
  const nlohmann::json c = ReadJson("cut/replay.json");
  EXPECT_TRUE(c["identical"].get<bool>());
  EXPECT_LT(c["events_read"].get<int>(), r["events_read"].get<int>());
}

TEST_F(MissionReplay, BadLogsAndCommandLinesAreErrorsNamingTheProblem) {
  const ToolRun missing = Tool("palace_mission --replay " + Path("none.lcmlog"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("none.lcmlog: no such log file"), std::string::npos)
      << missing.output;
  Write("text.lcmlog", "not an LCM log at all\n");
  const ToolRun text = Tool("palace_mission --replay " + Path("text.lcmlog"));
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_NE(text.output.find("no palace_sim step"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("cut short or corrupt"), std::string::npos) << text.output;
  const ToolRun dir = Tool("palace_mission --replay " + m_dir.string());
  EXPECT_EQ(dir.exit_code, 1);
  EXPECT_NE(dir.output.find("no such log file"), std::string::npos) << dir.output;
  const ToolRun log_without_sim = Tool("palace_mission --replay x --log y");
  EXPECT_EQ(log_without_sim.exit_code, 2);
  EXPECT_NE(log_without_sim.output.find("lcm-logger"), std::string::npos) << log_without_sim.output;
  const ToolRun two = Tool("palace_mission --simulate --replay x -o " + Path("o"));
  EXPECT_EQ(two.exit_code, 2);
  Write("exists.lcmlog", "x");
  const ToolRun exists =
      Tool("palace_mission --simulate -q -o " + Path("o") + " --log " + Path("exists.lcmlog"));
  EXPECT_EQ(exists.exit_code, 1);
  EXPECT_NE(exists.output.find("never overwritten"), std::string::npos) << exists.output;
}

}  // namespace
}  // namespace palace::mission
