// palace_track end to end: both modes' outputs and contracts (track.csv header, stats.json
// keys, mpe.csv columns), the synthetic sequence it reads, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A random texture shifted by (dx, dy) whole pixels per frame: the feature's truth is exact.
class TrackTool : public CliTest {
 protected:
  void WriteShiftedFrames(int frames, int dx, int dy, cv::Size size = {160, 120}) {
    cv::Mat base(size.height + 80, size.width + 80, CV_8UC1);
    cv::theRNG().state = 7;
    cv::randu(base, 0, 255);
    fs::create_directories(m_dir / "img");
    for (int i = 0; i < frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "img/f%03d.png", i);
      const cv::Rect roi(40 - i * dx, 40 - i * dy, size.width, size.height);
      ASSERT_TRUE(cv::imwrite(Path(name), base(roi)));
    }
  }
};

TEST_F(TrackTool, HelpAndUsageErrors) {
  const ToolRun help = Tool("palace_track --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--images 'GLOB'", "--sequence DIR", "--attitude-delay-s S",
                             "--no-sync", "--policy P", "--true-pixel"})
    EXPECT_NE(help.output.find(option), std::string::npos) << option;
  EXPECT_EQ(Tool("palace_track --frobnicate").exit_code, 2);
  EXPECT_EQ(Tool("palace_track --images 'x*.png' --pixel 1,2").exit_code, 2);      // no -o
  EXPECT_EQ(Tool("palace_track --images 'x*.png' -o " + Path("o")).exit_code, 2);  // no pixel
  EXPECT_EQ(Tool("palace_track --sequence a --images b -o " + Path("o")).exit_code, 2);
  const ToolRun even = Tool("palace_track --images 'x' --pixel 1,1 --template 20 -o " + Path("o"));
  EXPECT_EQ(even.exit_code, 2);
  EXPECT_NE(even.output.find("--template"), std::string::npos) << even.output;
  const ToolRun policy =
      Tool("palace_track --images 'x' --pixel 1,1 --policy best -o " + Path("o"));
  EXPECT_EQ(policy.exit_code, 2);
  EXPECT_NE(policy.output.find("--policy"), std::string::npos) << policy.output;
  EXPECT_EQ(Tool("palace_track --images 'x' --pixel 1,1 --no-sync -o " + Path("o")).exit_code, 2);
}

TEST_F(TrackTool, ImagesModeFollowsAShiftAndWritesTheContract) {
  WriteShiftedFrames(12, 2, 1);
  const ToolRun r = Tool("palace_track --images '" + Path("img/f*.png") +
                         "' --pixel 80,60 --policy first -o " + Path("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = ReadText(m_dir / "out" / "track.csv");
  ASSERT_EQ(csv.rfind("frame,file,u,v,coherence,state\n", 0), 0u) << csv.substr(0, 80);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  double u0 = 0, v0 = 0;
  int n = 0;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    std::string frame, file, u, v;
    std::getline(f, frame, ',');
    std::getline(f, file, ',');
    std::getline(f, u, ',');
    std::getline(f, v, ',');
    EXPECT_NE(file.find("f0"), std::string::npos);
    if (n == 0) {
      u0 = std::stod(u);
      v0 = std::stod(v);
    } else {
      EXPECT_NEAR(std::stod(u), u0 + 2 * n, 0.1) << line;
      EXPECT_NEAR(std::stod(v), v0 + n, 0.1) << line;
    }
    ++n;
  }
  EXPECT_EQ(n, 12);
  const json stats = json::parse(ReadText(m_dir / "out" / "stats.json"));
  EXPECT_EQ(stats["frames"], 12);
  EXPECT_EQ(stats["lost_frames"], 0);
  EXPECT_GT(stats["mean_ms"].get<double>(), 0);
  EXPECT_GE(stats["max_ms"].get<double>(), stats["mean_ms"].get<double>());
  EXPECT_TRUE(stats.contains("palace_build"));
}

TEST_F(TrackTool, ImagesModeRefusesBadInputNamingIt) {
  WriteShiftedFrames(3, 1, 0);
  const std::string glob = " --images '" + Path("img/f*.png") + "'";
  const ToolRun outside = Tool("palace_track" + glob + " --pixel 500,10 -o " + Path("o1"));
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_NE(outside.output.find("--pixel 500,10 is outside"), std::string::npos) << outside.output;
  EXPECT_FALSE(fs::exists(m_dir / "o1"));
  // A flat image: the tracker's refusal with the best eigenvalue, naming the file.
  fs::create_directories(m_dir / "flat");
  cv::imwrite(Path("flat/a.png"), cv::Mat(120, 160, CV_8UC1, cv::Scalar(90)));
  const ToolRun flat =
      Tool("palace_track --images '" + Path("flat/*.png") + "' --pixel 80,60 -o " + Path("o2"));
  EXPECT_EQ(flat.exit_code, 1);
  EXPECT_NE(flat.output.find("eigenvalue"), std::string::npos) << flat.output;
  EXPECT_NE(flat.output.find("a.png"), std::string::npos) << flat.output;
  // A frame of another size.
  cv::Mat small(60, 80, CV_8UC1, cv::Scalar(0));
  cv::randu(small, 0, 255);
  cv::imwrite(Path("img/f009.png"), small);
  const ToolRun sizes = Tool("palace_track" + glob + " --pixel 80,60 -o " + Path("o3"));
  EXPECT_EQ(sizes.exit_code, 1);
  EXPECT_NE(sizes.output.find("f009.png: 80x60"), std::string::npos) << sizes.output;
  EXPECT_FALSE(fs::exists(m_dir / "o3"));
  const ToolRun none =
      Tool("palace_track --images '" + Path("img/nothing*.png") + "' --pixel 1,1 -o " + Path("o4"));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("no file matches"), std::string::npos) << none.output;
}

// A short rendered hover, tracked with MPE: the sequence mode's outputs.
TEST_F(TrackTool, SequenceModeWritesTrackMpeStatsAndContactSheet) {
  ASSERT_EQ(
      Tool("palace_trajectory hover --center -13,16,-12 --yaw -90 --duration 2 -o " + Path("t.csv"))
          .exit_code,
      0);
  const ToolRun render = Tool("palace_render --trajectory " + Path("t.csv") +
                              " --track-point -13.5,9.07,0 -o " + Path("seq") + " > /dev/null");
  ASSERT_EQ(render.exit_code, 0) << render.output;
  const ToolRun r = Tool("palace_track --sequence " + Path("seq") + " -o " + Path("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadText(m_dir / "out" / "track.csv").rfind("frame,file,u,v,coherence,state\n", 0), 0u);
  // --attitude-rate, documented in --help, is taken (it was refused as unknown once).
  const ToolRun rate = Tool("palace_track -q --sequence " + Path("seq") +
                            " --attitude-rate 50 -o " + Path("out_rate"));
  EXPECT_EQ(rate.exit_code, 0) << rate.output;
  const std::string mpe = ReadText(m_dir / "out" / "mpe.csv");
  EXPECT_EQ(mpe.rfind("frame,t_s,north_m,east_m,down_m,height_m,latency_ms,status,flag,"
                      "true_north_m,true_east_m,true_down_m,error_horizontal_m,error_down_m\n",
                      0),
            0u)
      << mpe.substr(0, 200);
  const json s = json::parse(ReadText(m_dir / "out" / "stats.json"));
  EXPECT_EQ(s["frames"], 21);
  EXPECT_EQ(s["lost_frames"], 0);
  EXPECT_EQ(s["landing_point_frame"], 0);
  EXPECT_EQ(s["mpe"]["valid_frames"], 21);
  EXPECT_LT(s["mpe"]["rms_horizontal_m"].get<double>(), 0.2);
  EXPECT_LT(s["drift"]["max_px"].get<double>(), 2.0);
  EXPECT_TRUE(fs::exists(m_dir / "out" / "contact_sheet.png"));

  // Late attitude, synchronised: the same estimates, 250 ms later.
  const ToolRun late = Tool("palace_track -q --sequence " + Path("seq") +
                            " --attitude-delay-s 0.25 -o " + Path("late"));
  ASSERT_EQ(late.exit_code, 0) << late.output;
  const json l = json::parse(ReadText(m_dir / "late" / "stats.json"));
  EXPECT_NEAR(l["mpe"]["rms_horizontal_m"].get<double>(),
              s["mpe"]["rms_horizontal_m"].get<double>(), 1e-9);
  EXPECT_NEAR(l["mpe"]["mean_latency_ms"].get<double>(), 250, 1);

  // A laser reading outside the sensor's limits: flagged, not used, no jump.
  std::string frames = ReadText(m_dir / "seq" / "frames.csv");
  std::vector<std::string> lines;
  std::istringstream in(frames);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  auto replace_field = [](const std::string& line, int field, const std::string& value) {
    std::size_t start = 0;
    for (int i = 0; i < field; ++i)
      start = line.find(',', start) + 1;
    const std::size_t end = line.find(',', start);
    return line.substr(0, start) + value + line.substr(end);
  };
  lines[6] = replace_field(lines[6], 9, "900.0");
  std::ofstream out(m_dir / "seq" / "frames.csv");
  for (const auto& line : lines)
    out << line << "\n";
  out.close();
  const ToolRun bad_laser =
      Tool("palace_track -q --sequence " + Path("seq") + " -o " + Path("laser"));
  ASSERT_EQ(bad_laser.exit_code, 0) << bad_laser.output;
  const std::string mpe_laser = ReadText(m_dir / "laser" / "mpe.csv");
  EXPECT_NE(mpe_laser.find("\n5,0.5000,"), std::string::npos);
  const std::size_t row5 = mpe_laser.find("\n5,0.5000,");
  EXPECT_NE(mpe_laser.substr(row5, mpe_laser.find('\n', row5 + 1) - row5).find("laser_rejected"),
            std::string::npos)
      << mpe_laser.substr(row5, 200);
  const json sl = json::parse(ReadText(m_dir / "laser" / "stats.json"));
  EXPECT_LT(sl["mpe"]["max_error_step_m"].get<double>(), 0.3);
}

}  // namespace
