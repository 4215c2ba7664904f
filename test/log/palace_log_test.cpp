// palace_log end to end: logs written here with lcm::LogFile (and one through file:// LCM),
// holding several palace types and stereo pairs, read back by the tool: info, csv, images,
// cut, compare, types, and hostile logs (cut short, garbage, lying messages, no file).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "palace/bus/image_codec.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "support/tool_run.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;

constexpr std::int64_t kStartUtime = 1'700'000'000'000'000;

struct Event {
  std::string channel;
  std::int64_t utime;
  std::vector<std::uint8_t> data;
};

template <class T>
std::vector<std::uint8_t> Encode(const T& m) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
  return data;
}

void WriteLog(const std::string& path, const std::vector<Event>& events) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good()) << path;
  for (const Event& e : events) {
    lcm::LogEvent le;
    le.timestamp = e.utime;
    le.channel = e.channel;
    le.datalen = static_cast<std::int32_t>(e.data.size());
    le.data = const_cast<std::uint8_t*>(e.data.data());
    ASSERT_EQ(log.writeEvent(&le), 0);
  }
}

std::vector<Event> ReadLog(const std::string& path) {
  lcm::LogFile log(path, "r");
  std::vector<Event> events;
  EXPECT_TRUE(log.good()) << path;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    const auto* bytes = static_cast<const std::uint8_t*>(e->data);
    events.push_back({e->channel, e->timestamp, {bytes, bytes + e->datalen}});
  }
  return events;
}

cv::Mat Pattern(int seed) {
  cv::Mat m(12, 16, CV_8UC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>((r * 37 + c * 11 + seed * 53) % 256);
  return m;
}

palace::stereo_image_pair_t Pair(int seq, palace::bus::ImageEncoding encoding) {
  palace::stereo_image_pair_t p{};
  p.utime = kStartUtime + seq * 100'000;
  p.seq = seq;
  p.left_camera_id = "sim/left";
  p.right_camera_id = "sim/right";
  EXPECT_TRUE(
      palace::bus::EncodeStereoPair(Pattern(2 * seq), Pattern(2 * seq + 1), encoding, 90, &p));
  return p;
}

// A small flight: laser ranges at 50 Hz for 0.2 s, mission statuses (one with waypoints and a
// text that needs quoting), a dynamic state, and three stereo pairs (gray8, PNG, JPEG).
std::vector<Event> Flight() {
  std::vector<Event> events;
  for (int k = 0; k <= 10; ++k) {
    palace::laser_range_t r{};
    r.utime = kStartUtime + k * 20'000;
    r.seq = k;
    r.valid = k != 3;
    r.range_m = 10.0 + 0.5 * k;
    r.intensity = 0.25;
    events.push_back({"PALACE_LASER_RANGE", r.utime, Encode(r)});
  }
  for (int k = 0; k < 2; ++k) {
    palace::mission_status_t s{};
    s.utime = kStartUtime + 50'000 + k * 100'000;
    s.seq = k;
    s.state = palace::mission_status_t::STATE_FLYING;
    s.current_waypoint_id = k;
    s.height_above_ground_m = 12.5;
    s.text = k == 0 ? "say \"hi\", ok" : "plain";
    if (k == 1) {
      s.waypoints.resize(2);
      s.waypoints[1].id = 7;
      s.waypoints[1].p_inertial_m[2] = -20;
    }
    s.num_waypoints = static_cast<std::int32_t>(s.waypoints.size());
    events.push_back({"PALACE_MISSION_STATUS", s.utime, Encode(s)});
  }
  palace::dynamic_state_t d{};
  d.utime = kStartUtime + 60'000;
  d.p_inertial_m[0] = 1.5;
  events.push_back({"PALACE_DYNAMIC_STATE", d.utime, Encode(d)});
  using palace::bus::ImageEncoding;
  const ImageEncoding encodings[] = {ImageEncoding::kGray8, ImageEncoding::kPng,
                                     ImageEncoding::kJpeg};
  for (int seq = 0; seq < 3; ++seq) {
    const auto p = Pair(seq, encodings[seq]);
    events.push_back({"PALACE_STEREO_IMAGES", p.utime, Encode(p)});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.utime < b.utime; });
  return events;
}

json JsonOf(const ToolRun& run) {
  const auto open = run.output.find('{'), close = run.output.rfind('}');
  if (open == std::string::npos || close == std::string::npos) return json();
  return json::parse(run.output.substr(open, close - open + 1));
}

json Channel(const json& info, const std::string& name) {
  for (const json& c : info["channels"])
    if (c["channel"] == name) return c;
  return json();
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class LogTest : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    m_log = Path("flight.lcmlog");
    WriteLog(m_log, Flight());
  }
  std::string m_log;
};

TEST_F(LogTest, InfoListsChannelsWithTypesCountsRatesAndTimes) {
  const ToolRun run = Tool("palace_log info " + m_log + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json info = JsonOf(run);
  EXPECT_EQ(info["file"], m_log);
  EXPECT_EQ(info["events"], 17);
  EXPECT_NEAR(info["duration_s"].get<double>(), 0.2, 1e-9);
  ASSERT_EQ(info["channels"].size(), 4u) << info.dump(2);
  const json laser = Channel(info, "PALACE_LASER_RANGE");
  EXPECT_EQ(laser["type"], "laser_range_t");
  EXPECT_EQ(laser["count"], 11);
  EXPECT_NEAR(laser["rate_hz"].get<double>(), 50.0, 1e-9);
  EXPECT_NEAR(laser["first_s"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(laser["last_s"].get<double>(), 0.2, 1e-9);
  EXPECT_EQ(laser["bytes"], 11 * Encode(palace::laser_range_t{}).size());
  EXPECT_EQ(laser["undecodable"], 0);
  const json images = Channel(info, "PALACE_STEREO_IMAGES");
  EXPECT_EQ(images["type"], "stereo_image_pair_t");
  EXPECT_EQ(images["count"], 3);
  EXPECT_NEAR(images["rate_hz"].get<double>(), 10.0, 1e-9);
  const json state = Channel(info, "PALACE_DYNAMIC_STATE");
  EXPECT_EQ(state["count"], 1);
  EXPECT_EQ(state["rate_hz"], 0.0);  // one message: no rate
  EXPECT_NEAR(state["first_s"].get<double>(), 0.06, 1e-9);
  EXPECT_EQ(Channel(info, "PALACE_MISSION_STATUS")["type"], "mission_status_t");
  EXPECT_TRUE(info["problems"].empty());

  const ToolRun table = Tool("palace_log info " + m_log);
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_TRUE(std::regex_search(table.output, std::regex("PALACE_LASER_RANGE +laser_range_t +11 "
                                                         "+50\\.000 +0\\.000 +0\\.200")))
      << table.output;
}

TEST_F(CliTest, LogInfoReadsWhatFileLcmWrote) {
  const std::string log = Path("file_url.lcmlog");
  {
    lcm::LCM lcm("file://" + log + "?mode=w");
    ASSERT_TRUE(lcm.good());
    palace::laser_range_t r{};
    for (int k = 0; k < 3; ++k) {
      r.seq = k;
      ASSERT_EQ(lcm.publish("PALACE_LASER_RANGE", &r), 0);
    }
  }
  const ToolRun run = Tool("palace_log info " + log + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Channel(JsonOf(run), "PALACE_LASER_RANGE")["count"], 3) << run.output;
}

TEST_F(LogTest, CsvHasAHeaderFlattenedFieldsAndQuotedStrings) {
  const ToolRun run = Tool("palace_log csv " + m_log + " --channel PALACE_LASER_RANGE");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::istringstream lines(run.output);
  std::string header, first, fourth;
  std::getline(lines, header);
  std::getline(lines, first);
  for (int k = 0; k < 3; ++k)
    std::getline(lines, fourth);
  EXPECT_EQ(header, "log_time_s,log_utime,utime,seq,valid,range_m,intensity");
  EXPECT_EQ(first, "0.000000," + std::to_string(kStartUtime) + "," + std::to_string(kStartUtime) +
                       ",0,1,10,0.25");
  EXPECT_EQ(fourth, "0.060000," + std::to_string(kStartUtime + 60'000) + "," +
                        std::to_string(kStartUtime + 60'000) + ",3,0,11.5,0.25");

  const std::string csv = Path("status.csv");
  const ToolRun status =
      Tool("palace_log csv " + m_log + " --channel PALACE_MISSION_STATUS -o " + csv);
  ASSERT_EQ(status.exit_code, 0) << status.output;
  const auto rows = Lines(csv);
  ASSERT_EQ(rows.size(), 3u);
  // Two waypoints at most: every row has both's columns, the first's empty.
  EXPECT_NE(rows[0].find(",text,num_waypoints,waypoints_0_id,waypoints_0_p_inertial_m_0,"),
            std::string::npos)
      << rows[0];
  EXPECT_NE(rows[0].find(",waypoints_1_action"), std::string::npos) << rows[0];
  EXPECT_NE(rows[1].find(",\"say \"\"hi\"\", ok\",0,,,"), std::string::npos) << rows[1];
  EXPECT_NE(rows[2].find(",plain,2,0,0,0,0,"), std::string::npos) << rows[2];
  EXPECT_NE(rows[2].find(",7,0,0,-20,"), std::string::npos) << rows[2];
  const auto columns = [](const std::string& row) {
    return std::count(row.begin(), row.end(), ',');
  };
  EXPECT_EQ(columns(rows[0]), columns(rows[2]));
  EXPECT_EQ(columns(rows[0]), columns(rows[1]) - 1);  // the text's comma is in quotes

  const ToolRun images = Tool("palace_log csv " + m_log + " --channel PALACE_STEREO_IMAGES");
  ASSERT_EQ(images.exit_code, 0) << images.output;
  EXPECT_NE(images.output.find(",encoding,left_size,left_data_bytes,right_size,right_data_bytes\n"),
            std::string::npos)
      << images.output.substr(0, 300);
  EXPECT_NE(images.output.find(",sim/left,sim/right,16,12,0,192,192,192,192\n"), std::string::npos)
      << images.output.substr(0, 400);
}

TEST_F(LogTest, CsvRefusesMissingChannelsAndUnknownTypesByName) {
  const ToolRun missing = Tool("palace_log csv " + m_log + " --channel NOPE");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("no channel NOPE (its channels: PALACE_DYNAMIC_STATE"),
            std::string::npos)
      << missing.output;
  const std::string foreign = Path("foreign.lcmlog");
  WriteLog(foreign, {{"OTHER", kStartUtime, {1, 2, 3, 4, 5, 6, 7, 8, 9}}});
  const ToolRun unknown = Tool("palace_log csv " + foreign + " --channel OTHER");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.output.find("channel OTHER carries messages of fingerprint 0x0102030405060708"),
            std::string::npos)
      << unknown.output;
  const ToolRun info = Tool("palace_log info " + foreign + " --json");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(Channel(JsonOf(info), "OTHER")["type"], "unknown");
  EXPECT_EQ(Channel(JsonOf(info), "OTHER")["fingerprint"], "0x0102030405060708");
  const ToolRun no_channel = Tool("palace_log csv " + m_log);
  EXPECT_EQ(no_channel.exit_code, 2);
  EXPECT_NE(no_channel.output.find("--channel"), std::string::npos) << no_channel.output;
}

// The .lcm files' struct name and fields, in order: "type name;" or "type name[...];" lines.
std::map<std::string, std::vector<std::string>> LcmTypes(std::vector<std::string>* problems) {
  std::map<std::string, std::vector<std::string>> types;
  const std::regex field(
      R"(^\s*(?!const\b|package\b)([A-Za-z_][\w.]*)\s+(\w+)\s*((\[[^\]]*\])*)\s*;)");
  for (const auto& entry :
       fs::directory_iterator(fs::path(PALACE_SOURCE_DIR) / "lcmtypes/palace")) {
    if (entry.path().extension() != ".lcm") continue;
    const std::string name = entry.path().stem().string();
    std::vector<std::string>& fields = types[name];
    std::string previous;
    for (std::string line : Lines(entry.path().string())) {
      line = line.substr(0, line.find("//"));
      std::smatch m;
      if (!std::regex_search(line, m, field)) continue;
      fields.push_back(m[2]);
      // A variable-length array's length must be the field just before it (palace_log's
      // message walker reads it from there).
      const std::string dims = m[3];
      if (!dims.empty() && !std::isdigit(static_cast<unsigned char>(dims[1])) &&
          dims != "[" + previous + "]")
        problems->push_back(name + "." + m[2].str() + dims + " does not follow its length");
      previous = m[2];
    }
  }
  return types;
}

TEST(LogTypes, EveryLcmTypeInLcmtypesHasACsvWriterWithItsFields) {
  std::vector<std::string> problems;
  const auto lcm_types = LcmTypes(&problems);
  EXPECT_TRUE(problems.empty()) << problems.front();
  ASSERT_GE(lcm_types.size(), 26u);
  const ToolRun run = Tool("palace_log types --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::map<std::string, std::vector<std::string>> known;
  const json types = JsonOf(run);
  for (const json& t : types["types"])
    known[t["type"].get<std::string>()] = t["fields"].get<std::vector<std::string>>();
  for (const auto& [name, fields] : lcm_types) {
    ASSERT_TRUE(known.count(name)) << name << ".lcm has no CSV writer in tools/log";
    EXPECT_EQ(known[name], fields) << name;
  }
  EXPECT_EQ(known.size(), lcm_types.size());
}

TEST_F(LogTest, ImagesWritesLosslessPairsAsPngWithAnIndex) {
  const std::string dir = Path("images");
  const ToolRun run = Tool("palace_log images " + m_log + " -o " + dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("wrote 3 pairs"), std::string::npos) << run.output;
  for (int seq = 0; seq < 2; ++seq) {  // gray8 and PNG: pixel for pixel
    char name[32];
    std::snprintf(name, sizeof name, "%08d", seq);
    const cv::Mat left = cv::imread(dir + "/" + name + "_left.png", cv::IMREAD_UNCHANGED);
    const cv::Mat right = cv::imread(dir + "/" + name + "_right.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(left.empty()) << name;
    ASSERT_EQ(left.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(left, Pattern(2 * seq), cv::NORM_INF), 0.0) << name;
    EXPECT_EQ(cv::norm(right, Pattern(2 * seq + 1), cv::NORM_INF), 0.0) << name;
  }
  EXPECT_TRUE(fs::exists(dir + "/00000002_left.png"));  // JPEG, as decoded
  const auto rows = Lines(dir + "/images.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "index,seq,utime,log_time_s,width,height,encoding,left_file,right_file");
  EXPECT_EQ(rows[2], "1,1," + std::to_string(kStartUtime + 100'000) +
                         ",0.100000,16,12,png,00000001_left.png,00000001_right.png");

  const std::string some = Path("some");
  const ToolRun every = Tool("palace_log images " + m_log + " -o " + some + " --every 2 -q");
  ASSERT_EQ(every.exit_code, 0) << every.output;
  EXPECT_EQ(every.output, "");
  EXPECT_EQ(Lines(some + "/images.csv").size(), 3u);  // pairs 0 and 2
  EXPECT_TRUE(fs::exists(some + "/00000002_right.png"));
  const std::string range = Path("range");
  const ToolRun window =
      Tool("palace_log images " + m_log + " -o " + range + " --from 0.05 --to 0.2 -q");
  ASSERT_EQ(window.exit_code, 0) << window.output;
  const auto in_range = Lines(range + "/images.csv");
  ASSERT_EQ(in_range.size(), 2u);
  EXPECT_EQ(in_range[1].substr(0, 4), "1,1,");
  const ToolRun bad = Tool("palace_log images " + m_log + " -o " + some + " --every 0");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--every"), std::string::npos) << bad.output;
}

TEST_F(LogTest, CutKeepsATimeRangeAndChannelsWithTheirTimestamps) {
  const std::string out = Path("cut.lcmlog");
  const ToolRun run = Tool("palace_log cut " + m_log + " -o " + out +
                           " --from 0.04 --to 0.1 --channel PALACE_LASER_RANGE "
                           "--channel PALACE_DYNAMIC_STATE");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("kept 4 of 17 events"), std::string::npos) << run.output;
  const auto events = ReadLog(out);
  ASSERT_EQ(events.size(), 4u);
  const std::vector<std::int64_t> want = {40'000, 60'000, 60'000, 80'000};
  std::vector<Event> original = Flight();
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].utime - kStartUtime, want[i]) << i;
    EXPECT_TRUE(events[i].channel == "PALACE_LASER_RANGE" ||
                events[i].channel == "PALACE_DYNAMIC_STATE");
    const bool same = std::any_of(original.begin(), original.end(), [&](const Event& e) {
      return e.channel == events[i].channel && e.utime == events[i].utime &&
             e.data == events[i].data;
    });
    EXPECT_TRUE(same) << i;
  }
  const ToolRun regex =
      Tool("palace_log cut " + m_log + " -o " + out + " --channels 'PALACE_(MISSION|STEREO).*' -q");
  ASSERT_EQ(regex.exit_code, 0) << regex.output;
  EXPECT_EQ(ReadLog(out).size(), 5u);
  const ToolRun all = Tool("palace_log cut " + m_log + " -o " + out + " -q");
  ASSERT_EQ(all.exit_code, 0) << all.output;
  EXPECT_EQ(Bytes(out), Bytes(m_log));  // the whole log, byte for byte

  const ToolRun self = Tool("palace_log cut " + m_log + " -o " + m_log);
  EXPECT_EQ(self.exit_code, 2);
  EXPECT_NE(self.output.find("is the log being cut"), std::string::npos) << self.output;
  const ToolRun typo = Tool("palace_log cut " + m_log + " -o " + out + " --channel NOPE -q");
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_NE(typo.output.find("has no channel NOPE"), std::string::npos) << typo.output;
  const ToolRun both = Tool("palace_log cut " + m_log + " -o " + out + " --channel A --channels B");
  EXPECT_EQ(both.exit_code, 2);
  const ToolRun bad_regex = Tool("palace_log cut " + m_log + " -o " + out + " --channels '('");
  EXPECT_EQ(bad_regex.exit_code, 2);
  EXPECT_NE(bad_regex.output.find("not a regex"), std::string::npos) << bad_regex.output;
  const ToolRun backwards = Tool("palace_log cut " + m_log + " -o " + out + " --from 2 --to 1");
  EXPECT_EQ(backwards.exit_code, 2);
}

TEST_F(LogTest, CompareFindsIdenticalLogsAndTheFirstDifference) {
  const std::string copy = Path("copy.lcmlog");
  fs::copy_file(m_log, copy);
  const std::string channels = " --channel PALACE_LASER_RANGE --channel PALACE_STEREO_IMAGES";
  const ToolRun same = Tool("palace_log compare " + m_log + " " + copy + channels);
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("PALACE_LASER_RANGE: identical (11 messages)"), std::string::npos)
      << same.output;

  std::vector<Event> changed = Flight();
  for (Event& e : changed)
    if (e.channel == "PALACE_LASER_RANGE") {
      palace::laser_range_t r;
      ASSERT_GT(r.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
      if (r.seq == 4) r.range_m += 1e-9;
      e.data = Encode(r);
    }
  changed.pop_back();  // the last stereo pair
  const std::string other = Path("other.lcmlog");
  WriteLog(other, changed);
  const ToolRun differ = Tool("palace_log compare " + m_log + " " + other + channels + " --json");
  EXPECT_EQ(differ.exit_code, 1) << differ.output;
  const json j = JsonOf(differ);
  EXPECT_EQ(j["identical"], false);
  const json laser = j["channels"][0];
  EXPECT_EQ(laser["channel"], "PALACE_LASER_RANGE");
  EXPECT_EQ(laser["count_a"], 11);
  EXPECT_EQ(laser["count_b"], 11);
  EXPECT_EQ(laser["identical_pairs"], 10);
  EXPECT_EQ(laser["first_difference"]["index"], 4);
  EXPECT_EQ(laser["first_difference"]["utime_a"], kStartUtime + 80'000);
  EXPECT_EQ(laser["first_difference"]["utime_b"], kStartUtime + 80'000);
  EXPECT_EQ(laser["first_difference"]["field"], "range_m");
  const json images = j["channels"][1];
  EXPECT_EQ(images["count_a"], 3);
  EXPECT_EQ(images["count_b"], 2);
  EXPECT_EQ(images["identical_pairs"], 2);
  EXPECT_EQ(images["first_difference"]["index"], 2);
  EXPECT_TRUE(images["first_difference"]["utime_b"].is_null());

  const ToolRun typo = Tool("palace_log compare " + m_log + " " + copy + " --channel NOPE");
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_NE(typo.output.find("NOPE: in neither log"), std::string::npos) << typo.output;
  const ToolRun none = Tool("palace_log compare " + m_log + " " + copy);
  EXPECT_EQ(none.exit_code, 2);
  const ToolRun one = Tool("palace_log compare " + m_log + " --channel X");
  EXPECT_EQ(one.exit_code, 2);
  EXPECT_NE(one.output.find("give two logs A B"), std::string::npos) << one.output;
}

TEST_F(LogTest, HostileTruncatedLogIsReportedWithWhatWasRead) {
  const std::string bytes = Bytes(m_log);
  const std::string cut = Path("cut_short.lcmlog");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  const ToolRun run = Tool("palace_log info " + cut + " --json");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(cut + ": offset "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("cut short"), std::string::npos) << run.output;
  const json info = JsonOf(run);
  EXPECT_EQ(info["events"], 16);  // all but the last
  EXPECT_EQ(info["problems"].size(), 1u) << info.dump(2);
  const ToolRun csv = Tool("palace_log csv " + cut + " --channel PALACE_LASER_RANGE");
  EXPECT_EQ(csv.exit_code, 1);
  std::istringstream rows(csv.output);
  int laser_rows = 0;
  for (std::string row; std::getline(rows, row);)
    laser_rows += row.rfind("0.", 0) == 0;
  EXPECT_EQ(laser_rows, 11) << csv.output;  // every laser range came before the cut
  const std::string half = Path("half.lcmlog");
  std::ofstream(half, std::ios::binary) << bytes.substr(0, 30);  // inside the first header
  const ToolRun header = Tool("palace_log info " + half);
  EXPECT_EQ(header.exit_code, 1);
  EXPECT_NE(header.output.find("cut short"), std::string::npos) << header.output;
}

TEST_F(LogTest, HostileGarbageIsSkippedAndEveryEventStillRead) {
  const std::string bytes = Bytes(m_log);
  const std::string garbage = Path("garbage.lcmlog");
  const std::string noise = "\x01\x02 not an event at all \xED\xA1\xDA";
  // Garbage between events and after the last (where LCM's own reader drops that last event).
  const std::size_t second = bytes.find("\xED\xA1\xDA\x01", 4);
  std::ofstream(garbage, std::ios::binary)
      << bytes.substr(0, second) << noise << bytes.substr(second) << noise;
  const ToolRun run = Tool("palace_log info " + garbage + " --json");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const json info = JsonOf(run);
  EXPECT_EQ(info["events"], 17);
  ASSERT_EQ(info["problems"].size(), 2u) << info.dump(2);
  EXPECT_EQ(info["problems"][0]["offset"], second);
  EXPECT_NE(run.output.find("bytes without an event marker skipped"), std::string::npos);
  EXPECT_NE(run.output.find("bytes are not an LCM event"), std::string::npos) << run.output;
  // A header that lies about its sizes, then a good event: skipped, the good one read.
  const std::string lying = bytes.substr(0, second);
  std::string bad_header = "\xED\xA1\xDA\x01" + std::string(16, '\0') + "\x7F\xFF\xFF\xFF" +
                           std::string("\x7F\xFF\xFF\xFF");
  const std::string lies = Path("lies.lcmlog");
  std::ofstream(lies, std::ios::binary) << lying << bad_header << bytes.substr(second);
  const ToolRun lied = Tool("palace_log info " + lies + " --json");
  EXPECT_EQ(lied.exit_code, 1);
  EXPECT_EQ(JsonOf(lied)["events"], 17) << lied.output;
  EXPECT_NE(lied.output.find("impossible channel length"), std::string::npos) << lied.output;
  const std::string random = Path("random.bin");
  std::ofstream(random, std::ios::binary) << std::string(5000, 'x');
  const ToolRun not_log = Tool("palace_log info " + random);
  EXPECT_EQ(not_log.exit_code, 1);
  EXPECT_NE(not_log.output.find("not an LCM log?"), std::string::npos) << not_log.output;
}

TEST_F(LogTest, HostileMessagesThatDoNotDecodeAreCountedAndNamed) {
  std::vector<Event> events = Flight();
  palace::laser_range_t r{};
  std::vector<std::uint8_t> short_laser = Encode(r);
  short_laser.resize(short_laser.size() - 3);  // its fingerprint, then cut short
  events.push_back({"PALACE_LASER_RANGE", kStartUtime + 300'000, short_laser});
  palace::mission_status_t s{};
  std::vector<std::uint8_t> lying_status = Encode(s);
  for (int i = 0; i < 4; ++i)  // num_waypoints: the last 4 bytes, now 2^31 - 1
    lying_status[lying_status.size() - 4 + static_cast<std::size_t>(i)] = i == 0 ? 0x7F : 0xFF;
  events.push_back({"PALACE_MISSION_STATUS", kStartUtime + 300'000, lying_status});
  std::vector<std::uint8_t> bad_text = Encode(s);
  bad_text[8 + 8 + 8 + 1 + 4 + 8 + 3] = 0;  // the text's length (was 1): 0
  events.push_back({"PALACE_MISSION_STATUS", kStartUtime + 300'000, bad_text});
  auto pair = Pair(9, palace::bus::ImageEncoding::kPng);
  pair.width = 1 << 20;  // lies about the size of its PNG images
  events.push_back({"PALACE_STEREO_IMAGES", kStartUtime + 300'000, Encode(pair)});
  const std::string log = Path("lying.lcmlog");
  WriteLog(log, events);

  const ToolRun run = Tool("palace_log info " + log + " --json");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const json info = JsonOf(run);
  EXPECT_EQ(Channel(info, "PALACE_LASER_RANGE")["undecodable"], 1);
  EXPECT_EQ(Channel(info, "PALACE_LASER_RANGE")["count"], 12);
  EXPECT_EQ(Channel(info, "PALACE_MISSION_STATUS")["undecodable"], 2);
  EXPECT_NE(run.output.find("PALACE_LASER_RANGE event 17 (offset "), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("not a laser_range_t: cut short in 'intensity'"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("'waypoints' claims 2147483647 elements"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("'text' has an impossible string length 0"), std::string::npos)
      << run.output;

  const ToolRun csv = Tool("palace_log csv " + log + " --channel PALACE_MISSION_STATUS");
  EXPECT_EQ(csv.exit_code, 1);
  EXPECT_NE(csv.output.find("\n0.150000,"), std::string::npos) << csv.output;  // the good ones
  const std::string dir = Path("images");
  const ToolRun images = Tool("palace_log images " + log + " -o " + dir);
  EXPECT_EQ(images.exit_code, 1);
  EXPECT_NE(images.output.find("PALACE_STEREO_IMAGES event 20"), std::string::npos)
      << images.output;
  EXPECT_NE(images.output.find("wrote 3 pairs"), std::string::npos) << images.output;
  EXPECT_NE(images.output.find("1 did not decode"), std::string::npos) << images.output;
}

TEST_F(CliTest, LogChannelNamesThatAreNotUtf8StillGiveJson) {
  const std::string log = Path("names.lcmlog");
  WriteLog(log, {{"BAD\xFF\xFE", kStartUtime, Encode(palace::laser_range_t{})}});
  const ToolRun run = Tool("palace_log info " + log + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json info = JsonOf(run);  // parses: the bytes replaced, not a throw
  ASSERT_EQ(info["channels"].size(), 1u);
  EXPECT_EQ(info["channels"][0]["channel"].get<std::string>().substr(0, 3), "BAD");
  const ToolRun compare = Tool("palace_log compare " + log + " " + log + " --json --channel X");
  EXPECT_EQ(compare.exit_code, 1);
}

TEST_F(CliTest, LogMissingFilesDirectoriesAndBadCommandLinesAreNamed) {
  for (const std::string& command : std::vector<std::string>{
           "info", "csv --channel X", "images -o " + Path("i"), "cut -o " + Path("o.lcmlog")}) {
    const ToolRun missing = Tool("palace_log " + command + " " + Path("nope.lcmlog"));
    EXPECT_EQ(missing.exit_code, 1) << command;
    EXPECT_NE(missing.output.find("nope.lcmlog: cannot open"), std::string::npos) << missing.output;
    const ToolRun dir = Tool("palace_log " + command + " " + m_dir.string());
    EXPECT_EQ(dir.exit_code, 1) << command;
    EXPECT_NE(dir.output.find("is a directory, not an LCM log"), std::string::npos) << dir.output;
  }
  const ToolRun compare =
      Tool("palace_log compare " + Path("a") + " " + Path("b") + " --channel X");
  EXPECT_EQ(compare.exit_code, 1);
  EXPECT_EQ(Tool("palace_log").exit_code, 2);
  EXPECT_EQ(Tool("palace_log frobnicate").exit_code, 2);
  EXPECT_EQ(Tool("palace_log info a b").exit_code, 2);
  EXPECT_EQ(Tool("palace_log info --bogus x").exit_code, 2);
  const ToolRun help = Tool("palace_log --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("usage: palace_log COMMAND"), std::string::npos);
  for (const char* command : {"info", "csv", "images", "cut", "compare", "types"}) {
    const ToolRun h = Tool(std::string("palace_log ") + command + " --help");
    EXPECT_EQ(h.exit_code, 0) << command;
    EXPECT_NE(h.output.find(std::string("usage: palace_log ") + command), std::string::npos)
        << h.output;
  }
  EXPECT_EQ(Tool("palace_log --version").exit_code, 0);
}

}  // namespace
