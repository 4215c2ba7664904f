// Every tool on hostile input (ctest label `hostile`): lying headers, absurd sizes, NaN, inf
// and huge numbers, wrong types, directories for files, truncated and empty files. Each case
// must end with exit 1 or 2, a message naming the input at fault, no crash or "unexpected"
// error, and no output that claims success (the output folder stays empty).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;
namespace fs = std::filesystem;

constexpr const char* kGoodCahvor =
    "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 50 0 32\nV = 0 50 24\n"
    "O = 0 0 1\nR = 0 -0.1 0\n";
constexpr const char* kGoodRightCahvor =
    "Dimensions = 64 48\nC = 0.3 0 0\nA = 0 0 1\nH = 50 0 32\nV = 0 50 24\n"
    "O = 0 0 1\nR = 0 -0.1 0\n";

std::string BigEndian32(std::uint32_t v) {
  std::string b;
  for (int s = 24; s >= 0; s -= 8)
    b += static_cast<char>((v >> s) & 0xFF);
  return b;
}

class HostileTest : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    // Images.
    WriteBytes("huge.png", std::string("\x89PNG\r\n\x1a\n", 8) + BigEndian32(13) + "IHDR" +
                               BigEndian32(100000) + BigEndian32(100000) +
                               std::string("\x08\x00\x00\x00\x00", 5) + std::string(4, '\0'));
    cv::Mat grey(48, 64, CV_8UC1);
    cv::randu(grey, 0, 255);
    ASSERT_TRUE(cv::imwrite(Path("good.png"), grey));
    ASSERT_TRUE(cv::imwrite(Path("trunc.png"), grey));
    fs::resize_file(Path("trunc.png"), fs::file_size(Path("trunc.png")) / 2);
    WriteBytes("text.png", "this is not an image\n");
    WriteBytes("empty.png", "");
    fs::create_directories(m_dir / "dir.png");
    // Range maps (PFM).
    WriteBytes("huge.pfm", "Pf\n16000 16000\n-1.0\n" + std::string(64, '\0'));
    WriteBytes("trunc.pfm", "Pf\n64 48\n-1.0\n" + std::string(100, '\0'));
    WriteBytes("nan.pfm", "Pf\nnan 48\n-1.0\n" + std::string(64, '\0'));
    WriteBytes("text.pfm", "hello\n");
    fs::create_directories(m_dir / "dir.pfm");
    // Camera models.
    Write("good.cahvor", kGoodCahvor);
    Write("good_right.cahvor", kGoodRightCahvor);
    Write("huge.cahvor", std::string(kGoodCahvor).replace(13, 5, "100000 100000"));
    Write("nan.cahvor",
          std::string(kGoodCahvor).replace(std::string(kGoodCahvor).find("C = 0"), 5, "C = nan"));
    Write(
        "inf.cahvor",
        std::string(kGoodCahvor).replace(std::string(kGoodCahvor).find("H = 50"), 6, "H = 1e999"));
    Write("trunc.cahvor", std::string(kGoodCahvor).substr(0, 40));
    Write("text.cahvor", "\x01\x02 binary junk \xff\n");
    Write("empty.cahvor", "");
    fs::create_directories(m_dir / "dir.cahvor");
    // World files.
    Write("huge_world.yaml", "name: w\nground: {size_m: [1e7, 1e7]}\n");
    Write("nan_world.yaml", "name: w\nground: {size_m: [.nan, 240]}\n");
    Write("type_world.yaml", "name: w\nground: {size_m: big}\n");
    Write("trunc_world.yaml", "name: w\nground: {size_m: [240");
    Write("cars_world.yaml", "name: w\ncars: 7\n");
    fs::create_directories(m_dir / "dir_world.yaml");
    // Trajectories.
    const std::string header = "t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg\n";
    Write("nan_traj.csv", header + "0,0,0,-12,0,0,0\n0.1,nan,0,-12,0,0,0\n");
    Write("huge_traj.csv", header + "0,0,0,-12,0,0,0\n0.1,1e308,0,-12,0,0,0\n");
    Write("back_traj.csv", header + "0,0,0,-12,0,0,0\n0.5,0,0,-12,0,0,0\n0.2,0,0,-12,0,0,0\n");
    Write("text_traj.csv", "hello world\n");
    fs::create_directories(m_dir / "dir_traj.csv");
    // JSON.
    Write("text.json", "{ not json");
    fs::create_directories(m_dir / "dir.json");
  }
  void WriteBytes(const std::string& name, const std::string& bytes) const {
    std::ofstream(m_dir / name, std::ios::binary) << bytes;
  }

  // Runs a tool on a hostile input: exit 1 or 2, the input named, no crash, nothing written
  // to `out` (when given).
  void ExpectRefused(const std::string& command, const std::string& names,
                     const std::string& out = "", const std::string& stdin_text = "") {
    SCOPED_TRACE(command);
    if (!out.empty()) fs::remove_all(m_dir / out);
    const ToolRun r = Tool(command, stdin_text);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code << ": " << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos)
        << "the message does not name '" << names << "': " << r.output;
    for (const char* bad : {"unexpected error", "terminate called", "Aborted", "Assertion",
                            "Segmentation", "[ WARN", "Logging before"})
      EXPECT_EQ(r.output.find(bad), std::string::npos) << r.output;
    EXPECT_LE(r.output.size(), 4000u) << "a flood of output: " << r.output.substr(0, 400);
    if (!out.empty() && fs::exists(m_dir / out))
      for (const auto& entry : fs::recursive_directory_iterator(m_dir / out))
        ADD_FAILURE() << command << " wrote " << entry.path();
  }
  std::string P(const std::string& name) const { return Path(name); }
};

const char* const kBadImages[] = {"huge.png",  "trunc.png", "text.png",
                                  "empty.png", "dir.png",   "absent.png"};
const char* const kBadModels[] = {"huge.cahvor", "nan.cahvor",   "inf.cahvor", "trunc.cahvor",
                                  "text.cahvor", "empty.cahvor", "dir.cahvor", "absent.cahvor"};
const char* const kBadRanges[] = {"huge.pfm", "trunc.pfm", "nan.pfm",
                                  "text.pfm", "dir.pfm",   "absent.pfm"};
const char* const kBadWorlds[] = {"huge_world.yaml",  "nan_world.yaml",  "type_world.yaml",
                                  "trunc_world.yaml", "cars_world.yaml", "dir_world.yaml",
                                  "absent_world.yaml"};
const char* const kBadTrajectories[] = {"nan_traj.csv",  "huge_traj.csv", "back_traj.csv",
                                        "text_traj.csv", "dir_traj.csv",  "absent_traj.csv"};

TEST_F(HostileTest, Cmod) {
  for (const char* m : kBadModels)
    ExpectRefused("palace_cmod info " + P(m), m);
  for (const char* m : kBadModels)
    ExpectRefused("palace_cmod convert " + P(m) + " " + P("out.yaml"), m);
  for (const char* line : {"1 2\n", "nan x 5\n", "1e999 0 5\n", "1 2 3 4\n"})
    ExpectRefused("palace_cmod project " + P("good.cahvor"), "stdin line 1", "", line);
  ExpectRefused("palace_cmod unproject " + P("good.cahvor"), "stdin line 1", "", "5\n");
}

TEST_F(HostileTest, Stereo) {
  const std::string models =
      " --left-model " + P("good.cahvor") + " --right-model " + P("good_right.cahvor");
  for (const char* image : kBadImages) {
    ExpectRefused("palace_stereo --left " + P(image) + " --right " + P("good.png") + models +
                      " -o " + P("out"),
                  image, "out");
    ExpectRefused("palace_stereo --rectified --left " + P("good.png") + " --right " + P(image) +
                      " -o " + P("out"),
                  image, "out");
  }
  for (const char* m : kBadModels)
    ExpectRefused("palace_stereo --left " + P("good.png") + " --right " + P("good.png") +
                      " --left-model " + P(m) + " --right-model " + P("good_right.cahvor") +
                      " -o " + P("out"),
                  m, "out");
  for (const char* number : {"nan", "1e308", "-5", "abc", "inf"})
    ExpectRefused("palace_stereo --rectified --left " + P("good.png") + " --right " +
                      P("good.png") + " --max-disparity " + number + " -o " + P("out"),
                  "--max-disparity", "out");
}

TEST_F(HostileTest, Slad) {
  const std::string tail = " --attitude 0,0,0 --camera-pitch -60 -o " + P("out");
  for (const char* range : kBadRanges)
    ExpectRefused("palace_slad --range " + P(range) + " --model " + P("good.cahvor") + tail, range,
                  "out");
  for (const char* m : kBadModels)
    ExpectRefused("palace_slad --range " + P("trunc.pfm") + " --model " + P(m) + tail, m, "out");
  // A valid range map for the inputs that follow.
  {
    std::string raster(64 * 48 * 4, '\0');
    WriteBytes("zero.pfm", "Pf\n64 48\n-1.0\n" + raster);
  }
  const std::string good = "palace_slad --range " + P("zero.pfm") + " --model " + P("good.cahvor");
  for (const char* image : kBadImages)
    ExpectRefused(good + " --image " + P(image) + tail, image, "out");
  cv::Mat other(30, 20, CV_8UC3, cv::Scalar(9, 9, 9));
  ASSERT_TRUE(cv::imwrite(Path("other_size.png"), other));
  ExpectRefused(good + " --image " + P("other_size.png") + tail, "other_size.png", "out");
  for (const char* stats : {"text.json", "dir.json", "absent.json"})
    ExpectRefused(good + " --stereo-stats " + P(stats) + tail, stats, "out");
  for (const char* attitude : {"1e308,0,0", "nan,0,0", "0,inf,0", "0,0", "a,b,c"})
    ExpectRefused(good + " --attitude " + attitude + " --camera-pitch -60 -o " + P("out"),
                  "--attitude", "out");
  const ToolRun huge = Tool(good + " --attitude 1e308,0,0 --camera-pitch -60 -o " + P("out"));
  EXPECT_LT(huge.output.size(), 300u) << "a 309-digit echo: " << huge.output;
}

TEST_F(HostileTest, Render) {
  for (const char* w : kBadWorlds)
    ExpectRefused("palace_render --world " + P(w) + " -o " + P("out"), w, "out");
  for (const char* m : kBadModels)
    ExpectRefused("palace_render --left-model " + P(m) + " --right-model " +
                      P("good_right.cahvor") + " -o " + P("out"),
                  m, "out");
  for (const char* t : kBadTrajectories)
    ExpectRefused("palace_render --trajectory " + P(t) + " -o " + P("out"), t, "out");
  for (const char* pose : {"1e308,0,-12,0,0,0", "0,1e6,-12,0,0,0", "0,0,-1e9,0,0,0",
                           "nan,0,-12,0,0,0", "0,0,5,0,0,0", "0,0,-12,0,95,0", "0,0,-12"})
    ExpectRefused("palace_render --pose " + std::string(pose) + " -o " + P("out"), "pose", "out");
  // A model the renderer could read but should not try to render: 6400 x 4800.
  std::string big(kGoodCahvor), big_right(kGoodRightCahvor);
  Write("big.cahvor", big.replace(13, 5, "6400 4800"));
  Write("big_right.cahvor", big_right.replace(13, 5, "6400 4800"));
  ExpectRefused("palace_render --left-model " + P("big.cahvor") + " --right-model " +
                    P("big_right.cahvor") + " -o " + P("out"),
                "6400x4800", "out");
}

TEST_F(HostileTest, WorldAndTrajectory) {
  for (const char* w : kBadWorlds)
    ExpectRefused("palace_world check " + P(w), w);
  ExpectRefused("palace_world check " + P("huge_world.yaml"), "at most");
  for (const char* number : {"nan", "1e308", "-1", "x"})
    ExpectRefused(
        "palace_trajectory hover --duration " + std::string(number) + " -o " + P("out/t.csv"),
        "--duration", "out");
  ExpectRefused("palace_trajectory hover --center 0,0,1e308 -o " + P("out/t.csv"), "--center",
                "out");
  ExpectRefused("palace_trajectory glide --rate 1e9 -o " + P("out/t.csv"), "--rate", "out");
}

TEST_F(HostileTest, CalibrationTools) {
  for (const char* image : kBadImages) {
    ExpectRefused("palace_calibrate --board dots:10x7:0.04 --left '" + P("good.png") +
                      "' --right '" + P(image) + "' -o " + P("out"),
                  image, "out");
    ExpectRefused("palace_calib_compare -q --board chess:9x6:0.025 --left '" + P(image) +
                      "' --right '" + P("good.png") + "'",
                  image);
  }
  for (const char* board : {"dots:1e9x7:0.04", "dots:10x7:nan", "dots:10x7:-1", "chess:0x0:1"})
    ExpectRefused("palace_calibrate --board " + std::string(board) + " --left '" + P("good.png") +
                      "' --right '" + P("good.png") + "' -o " + P("out"),
                  "board", "out");
  for (const char* m : kBadModels)
    ExpectRefused("palace_render_board --left " + P(m) + " --right " + P("good_right.cahvor") +
                      " -o " + P("out"),
                  m, "out");
  ExpectRefused("palace_render_board --views 1e9 -o " + P("out"), "--views", "out");
}

TEST_F(HostileTest, Campaign) {
  fs::create_directories(m_dir / "shard");
  Write("shard/trials.jsonl", "{\"not\": \"a trial\"}\n{ truncated");
  ExpectRefused("palace_campaign merge " + P("shard") + " -o " + P("out"), "trials.jsonl", "out");
  ExpectRefused("palace_campaign merge " + P("absent_shard") + " -o " + P("out"), "absent_shard",
                "out");
  for (const char* trials : {"0", "nan", "1e308", "-3"})
    ExpectRefused("palace_campaign slad --trials " + std::string(trials) + " -o " + P("out"),
                  "--trials", "out");
  ExpectRefused("palace_campaign slad --trials 1 --shard 3/2 -o " + P("out"), "--shard", "out");
}

// palace_track: bad images, pixels, featureless regions, sizes; sequences with broken
// frames.csv (missing or backward times, NaN attitude), models and images.
TEST_F(HostileTest, Track) {
  for (const char* image : kBadImages)
    ExpectRefused("palace_track --images '" + P(image) + "' --pixel 10,10 -o " + P("out"), image,
                  "out");
  ExpectRefused("palace_track --images '" + P("good.png") + "' --pixel 1e308,10 -o " + P("out"),
                "--pixel", "out");
  ExpectRefused("palace_track --images '" + P("good.png") + "' --pixel nan,10 -o " + P("out"),
                "--pixel", "out");
  ExpectRefused("palace_track --images '" + P("good.png") + "' --pixel 64,10 -o " + P("out"),
                "--pixel", "out");
  cv::imwrite(P("flat.png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)));
  ExpectRefused("palace_track --images '" + P("flat.png") + "' --pixel 32,24 -o " + P("out"),
                "eigenvalue", "out");
  fs::create_directories(m_dir / "sizes");
  cv::Mat a(48, 64, CV_8UC1), b(40, 64, CV_8UC1);
  cv::randu(a, 0, 255);
  cv::randu(b, 0, 255);
  cv::imwrite(P("sizes/a.png"), a);
  cv::imwrite(P("sizes/b.png"), b);
  ExpectRefused("palace_track --images '" + P("sizes/*.png") + "' --pixel 32,24 -o " + P("out"),
                "b.png", "out");
  for (const char* n : {"nan", "-1", "1e308"})
    ExpectRefused(
        "palace_track --sequence " + P("seq") + " --attitude-delay-s " + n + " -o " + P("out"),
        "--attitude-delay-s", "out");
  // Sequences: a folder with the models and a frames.csv per case.
  const std::string header =
      "frame,t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg,laser_true_m,"
      "laser_measured_m,track_u,track_v,track_visible\n";
  const std::string row0 = "0,0.0,0,0,-12,0,0,0,13.9,13.9,32,24,1\n";
  const std::pair<const char*, std::string> cases[] = {
      {"line 3: t_s", header + row0 + "1,,0,0,-12,0,0,0,13.9,13.9,32,24,1\n"},
      {"line 3: t_s = 0.0 is not after", header + row0 + "1,0.0,0,0,-12,0,0,0,13.9,13.9,32,24,1\n"},
      {"line 3: t_s = -0.1", header + row0 + "1,-0.1,0,0,-12,0,0,0,13.9,13.9,32,24,1\n"},
      {"line 3: roll_deg", header + row0 + "1,0.1,0,0,-12,nan,0,0,13.9,13.9,32,24,1\n"},
      {"line 3: yaw_deg", header + row0 + "1,0.1,0,0,-12,0,0,inf,13.9,13.9,32,24,1\n"},
      {"line 2: frame", header + "x,0.0,0,0,-12,0,0,0,13.9,13.9,32,24,1\n"},
      {"no column 't_s'", "frame,north_m\n0,1\n"},
      {"no frames", header},
      {"line 2: 3 fields", header + "0,0.0,0\n"},
  };
  int k = 0;
  for (const auto& [names, csv] : cases) {
    const std::string seq = "seq" + std::to_string(k++);
    fs::create_directories(m_dir / seq / "frames");
    Write(seq + "/frames.csv", csv);
    Write(seq + "/sequence.json", "{\"camera_pitch_deg\": -60}");
    Write(seq + "/left.cahvor", kGoodCahvor);
    Write(seq + "/right.cahvor", kGoodRightCahvor);
    ExpectRefused("palace_track --sequence " + P(seq) + " -o " + P("out"), names, "out");
    ExpectRefused("palace_track --sequence " + P(seq) + " -o " + P("out"), "frames.csv", "out");
  }
  // A good frames.csv with bad models, sequence.json and images.
  fs::create_directories(m_dir / "seqm" / "frames");
  Write("seqm/frames.csv", header + row0);
  Write("seqm/right.cahvor", kGoodRightCahvor);
  for (const char* m : kBadModels) {
    if (fs::exists(m_dir / m) && !fs::is_directory(m_dir / m))
      fs::copy_file(m_dir / m, m_dir / "seqm" / "left.cahvor",
                    fs::copy_options::overwrite_existing);
    else
      fs::remove_all(m_dir / "seqm" / "left.cahvor");
    Write("seqm/sequence.json", "{\"camera_pitch_deg\": -60}");
    ExpectRefused("palace_track --sequence " + P("seqm") + " -o " + P("out"), "left.cahvor", "out");
  }
  Write("seqm/left.cahvor", kGoodCahvor);
  for (const char* j : {"{ not json", "{\"camera_pitch_deg\": 1e308}", "[]"}) {
    Write("seqm/sequence.json", j);
    ExpectRefused("palace_track --sequence " + P("seqm") + " -o " + P("out"), "sequence.json",
                  "out");
  }
  Write("seqm/sequence.json", "{\"camera_pitch_deg\": -60}");
  for (const char* image : kBadImages) {
    fs::remove_all(m_dir / "seqm" / "frames" / "000000_left.png");
    if (fs::exists(m_dir / image)) fs::copy(m_dir / image, m_dir / "seqm/frames/000000_left.png");
    ExpectRefused("palace_track --sequence " + P("seqm") + " -o " + P("out"), "000000_left.png",
                  "out");
  }
  fs::remove_all(m_dir / "seqm" / "frames" / "000000_left.png");
  cv::imwrite(P("seqm/frames/000000_left.png"), b);  // 64x40 for a 64x48 model
  ExpectRefused("palace_track --sequence " + P("seqm") + " -o " + P("out"), "64x40", "out");
  cv::imwrite(P("seqm/frames/000000_left.png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)));
  ExpectRefused("palace_track --sequence " + P("seqm") + " -o " + P("out"), "eigenvalue", "out");
  ExpectRefused("palace_track --sequence " + P("absent_seq") + " -o " + P("out"), "absent_seq",
                "out");
}

}  // namespace
