// palace_slad end to end: render → stereo → SLAD on a scene with one obstacle, the PLY input,
// and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "palace/core/pfm.hpp"
#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;

// Looking north from 10 m at a 1.5 m box 6 m ahead; open ground all round.
constexpr const char* kSladWorld = R"(name: slad test
ground: {size_m: [80, 80], texture_seed: 5, albedo: 0.35}
boxes:
  - {center_ne_m: [6, 0], heading_deg: 10, size_m: [1.5, 1.0, 0.5], albedo: 0.6}
viewpoints:
  - {name: hover, position_ned_m: [0, 0, -10], attitude_deg: [0, 0, 0], camera_pitch_deg: -60}
)";

class SladTool : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    Write("lot.yaml", kSladWorld);
  }
  nlohmann::json Site(const std::string& dir) const {
    std::ifstream in(Path(dir + "/site.json"));
    return nlohmann::json::parse(in);
  }
  // The world's nominal view rendered into r/, ranged by palace_stereo into s/, judged by
  // palace_slad into out/ (level, θc −60°).
  void RenderRangeAndJudge(const std::string& world) {
    ASSERT_EQ(Tool("palace_render --world " + world + " -o " + Path("r")).exit_code, 0);
    ASSERT_EQ(Tool("palace_stereo --left " + Path("r/left.png") + " --right " +
                   Path("r/right.png") + " --left-model " + Path("r/left.cahvor") +
                   " --right-model " + Path("r/right.cahvor") + " -o " + Path("s"))
                  .exit_code,
              0);
    const ToolRun run =
        Tool("palace_slad --range " + Path("s/range.pfm") + " --model " +
             Path("s/left_rect.cahvor") + " --attitude 0,0,0 --camera-pitch -60 -o " + Path("out"));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
};

TEST_F(SladTool, ChoosesASiteAwayFromTheBoxOnStereoRange) {
  ASSERT_NO_FATAL_FAILURE(RenderRangeAndJudge(Path("lot.yaml")));
  const auto site = Site("out");
  ASSERT_TRUE(site["found"].get<bool>()) << site.dump();
  // The contract: found, pixel [u, v], point [n, e, d], confidence.
  ASSERT_EQ(site["pixel"].size(), 2u);
  ASSERT_EQ(site["point"].size(), 3u);
  const double n = site["point"][0], e = site["point"][1], d = site["point"][2];
  EXPECT_NEAR(d, 10.0, 0.15);  // on the ground, 10 m below the camera
  // The box (1.5 × 1.0 m at 6 m north of the vehicle; the camera sits at the vehicle's
  // reference point here) stays outside the 1.5 m footprint radius with room to spare.
  EXPECT_GT(std::hypot(n - 6.0, e - 0.0), 1.5 + 0.9);
  EXPECT_GT(site["confidence"].get<double>(), 0.0);
  EXPECT_LE(site["confidence"].get<double>(), 1.0);
  EXPECT_EQ(site["palace_build"].get<std::string>().rfind("palace ", 0), 0u) << site.dump();
  const double u = site["pixel"][0], v = site["pixel"][1];
  EXPECT_TRUE(u >= 0 && u < 640 && v >= 0 && v < 480);
  // The noise model took the frame's expected disparity error from palace_stereo's stats.json
  // beside the range map, where larger than the calibrated 0.1 px.
  std::ifstream stats_in(Path("s/stats.json"));
  const auto stats = nlohmann::json::parse(stats_in);
  const double expected = stats.at("disparity_sigma_px").get<double>();
  EXPECT_GT(expected, 0.03);
  EXPECT_LT(expected, 0.3);
  EXPECT_DOUBLE_EQ(site["measured_disparity_sigma_px"].get<double>(), expected);
  EXPECT_DOUBLE_EQ(site["disparity_sigma_px"].get<double>(), std::max(0.1, expected));
  for (const char* f :
       {"elevation.png", "slope.png", "roughness.png", "safe_distance.png", "cost.png",
        "safe_landing.png", "slad_maps.png", "left_site.png", "elevation.pfm", "cost.pfm"})
    EXPECT_TRUE(palace::test::fs::exists(Path(std::string("out/") + f))) << f;

  // The PLY of the same range map gives the same decision.
  const ToolRun ply =
      Tool("palace_slad --range " + Path("s/range.ply") + " --model " + Path("s/left_rect.cahvor") +
           " --attitude 0,0,0 --camera-pitch -60 -o " + Path("ply"));
  ASSERT_EQ(ply.exit_code, 0) << ply.output;
  const auto from_ply = Site("ply");
  ASSERT_TRUE(from_ply["found"].get<bool>());
  EXPECT_NEAR(from_ply["point"][0].get<double>(), n, 0.3);
  EXPECT_NEAR(from_ply["point"][1].get<double>(), e, 0.3);

  // Straight from the renderer's exact range and its (unrectified) model too.
  const ToolRun truth =
      Tool("palace_slad --range " + Path("r/range.pfm") + " --model " + Path("r/left.cahvor") +
           " --attitude 0,0,0 --camera-pitch -60 -o " + Path("truth"));
  ASSERT_EQ(truth.exit_code, 0) << truth.output;
  EXPECT_TRUE(Site("truth")["found"].get<bool>());
  EXPECT_FALSE(Site("truth").contains("measured_disparity_sigma_px"));  // no stats.json there
  EXPECT_DOUBLE_EQ(Site("truth")["disparity_sigma_px"].get<double>(), 0.1);
  // Without stats.json the noise is estimated from the map itself: the exact one has none, so
  // the calibration stands.
  EXPECT_EQ(Site("truth")["noise_source"], "range_map") << Site("truth").dump();
  EXPECT_LT(Site("truth")["range_map_disparity_sigma_px"].get<double>(), 0.01);
  EXPECT_EQ(site["noise_source"], "stereo_stats");

  // A dim frame's stats raise the model's σ_d and with it the limit; "none" reads nothing.
  Write("dim.json", R"({"disparity_sigma_px": 0.2})");
  const std::string on_stereo = "palace_slad --range " + Path("s/range.pfm") + " --model " +
                                Path("s/left_rect.cahvor") + " --attitude 0,0,0 --camera-pitch -60";
  const ToolRun dim =
      Tool(on_stereo + " --stereo-stats " + Path("dim.json") + " -o " + Path("dim"));
  ASSERT_EQ(dim.exit_code, 0) << dim.output;
  EXPECT_DOUBLE_EQ(Site("dim")["disparity_sigma_px"].get<double>(), 0.2);
  EXPECT_GE(Site("dim")["roughness_limit_m"].get<double>(),
            site["roughness_limit_m"].get<double>());
  const ToolRun off = Tool(on_stereo + " --stereo-stats none -o " + Path("off"));
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_DOUBLE_EQ(Site("off")["disparity_sigma_px"].get<double>(), 0.1);
  EXPECT_EQ(Site("off")["noise_source"], "calibrated");

  // The stereo's range map made noisier (0.4 px of disparity noise on every pixel, f·b = 520)
  // and left without its stats.json: the estimate from the map raises the model's σ_d.
  {
    auto stereo = palace::ReadPfm(Path("s/range.pfm"));
    ASSERT_TRUE(stereo) << stereo.error().message;
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0, 0.4);
    for (float& r : stereo->data)
      if (std::isfinite(r) && r > 0) {
        const double disparity = 520.0 / double{r};
        r = static_cast<float>(double{r} * disparity / (disparity + noise(rng)));
      }
    palace::test::fs::create_directories(Path("noisy"));
    ASSERT_TRUE(palace::WritePfm(Path("noisy/range.pfm"), stereo->data.data(), stereo->width,
                                 stereo->height, 1));
  }
  const ToolRun noisy = Tool("palace_slad --range " + Path("noisy/range.pfm") + " --model " +
                             Path("s/left_rect.cahvor") +
                             " --attitude 0,0,0 --camera-pitch -60 -o " + Path("noisy_out"));
  ASSERT_EQ(noisy.exit_code, 0) << noisy.output;
  const auto from_map = Site("noisy_out");
  EXPECT_EQ(from_map["noise_source"], "range_map") << from_map.dump();
  EXPECT_NEAR(from_map["range_map_disparity_sigma_px"].get<double>(), 0.4, 0.06);
  EXPECT_DOUBLE_EQ(from_map["disparity_sigma_px"].get<double>(),
                   from_map["range_map_disparity_sigma_px"].get<double>());
  Write("bare.json", R"({"density": 0.9})");
  const ToolRun bare =
      Tool(on_stereo + " --stereo-stats " + Path("bare.json") + " -o " + Path("o"));
  EXPECT_EQ(bare.exit_code, 1);  // bad input, not a bad command line
  EXPECT_NE(bare.output.find("bare.json: no disparity_sigma_px"), std::string::npos) << bare.output;
  const ToolRun count = Tool(on_stereo + " --stereo-stats " + Path("dim.json") + "," +
                             Path("dim.json") + " -o " + Path("o"));
  EXPECT_EQ(count.exit_code, 2);
  EXPECT_NE(count.output.find("2 files for 1 range frames"), std::string::npos) << count.output;

  // Two hover frames (here the same one twice) averaged: the same decision, the frames counted,
  // the limit no higher; a list of frames must be range.pfm files.
  const ToolRun two =
      Tool("palace_slad --range " + Path("s/range.pfm") + "," + Path("s/range.pfm") + " --model " +
           Path("s/left_rect.cahvor") + " --attitude 0,0,0 --camera-pitch -60 -o " + Path("two"));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto averaged = Site("two");
  EXPECT_EQ(averaged["frames"], 2);
  ASSERT_TRUE(averaged["found"].get<bool>()) << averaged.dump();
  EXPECT_NEAR(averaged["point"][0].get<double>(), n, 0.3);
  EXPECT_LE(averaged["roughness_limit_m"].get<double>(), site["roughness_limit_m"].get<double>());
  const ToolRun mixed =
      Tool("palace_slad --range " + Path("s/range.pfm") + "," + Path("s/range.ply") + " --model " +
           Path("s/left_rect.cahvor") + " --attitude 0,0,0 --camera-pitch -60 -o " + Path("mixed"));
  EXPECT_EQ(mixed.exit_code, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("range.ply"), std::string::npos) << mixed.output;
}

// The bundled open ground on a real aerial photograph (shared data, read in place; its river
// band has little texture): rendered, ranged and judged, the site keeps its footprint clear of
// all six 0.3–0.5 m boxes.
TEST_F(SladTool, SharedDataPhotographicGroundGivesASiteClearOfTheBoxes) {
  const std::string world = std::string(PALACE_SOURCE_DIR) + "/data/worlds/open_ground_aero3.yaml";
  ASSERT_NO_FATAL_FAILURE(RenderRangeAndJudge(world));
  const auto site = Site("out");
  ASSERT_TRUE(site["found"].get<bool>()) << site.dump();
  const double n = site["point"][0], e = site["point"][1];
  EXPECT_NEAR(site["point"][2].get<double>(), 12.0, 0.15);
  const double boxes[][2] = {{4, -3.5}, {7, -4}, {10, -3}, {5.5, -6.5}, {8.5, -7}, {12, -5.5}};
  for (const auto& b : boxes)  // footprint radius + the largest box's half-diagonal
    EXPECT_GT(std::hypot(n - b[0], e - b[1]), 1.5 + 0.36) << b[0] << ", " << b[1];
}

TEST_F(SladTool, AnEmptyRangeMapIsNoSiteNotAnError) {
  Write("l.cahvor", "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 50 0 32\nV = 0 50 24\n");
  std::vector<float> holes(64 * 48, std::numeric_limits<float>::quiet_NaN());
  ASSERT_TRUE(palace::WritePfm(Path("holes.pfm"), holes.data(), 64, 48, 1));
  const ToolRun r = Tool("palace_slad --range " + Path("holes.pfm") + " --model " +
                         Path("l.cahvor") + " --attitude 0,0,0 --camera-pitch -90 -o " + Path("o"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto site = Site("o");
  EXPECT_FALSE(site["found"].get<bool>());
  EXPECT_NE(site["reason"].get<std::string>().find("no range data"), std::string::npos);
  EXPECT_TRUE(site["roughness_limit_m"].is_null()) << site.dump();  // nothing was judged
}

TEST_F(SladTool, BadInputIsNamed) {
  const ToolRun help = Tool("palace_slad --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--camera-pitch DEG"), std::string::npos);
  Write("l.cahvor", "Dimensions = 64 48\nC = 0 0 0\nA = 0 0 1\nH = 50 0 32\nV = 0 50 24\n");
  std::vector<float> flat(64 * 48, 10.0f);
  ASSERT_TRUE(palace::WritePfm(Path("flat.pfm"), flat.data(), 64, 48, 1));
  const std::string base = "palace_slad --range " + Path("flat.pfm") + " --model " +
                           Path("l.cahvor") + " -o " + Path("o");
  const ToolRun missing = Tool(base + " --camera-pitch -90");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("--attitude"), std::string::npos) << missing.output;
  const ToolRun nan = Tool(base + " --attitude nan,0,0 --camera-pitch -90");
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.output.find("nan"), std::string::npos) << nan.output;
  const ToolRun roll = Tool(base + " --attitude 95,0,0 --camera-pitch -90");
  EXPECT_EQ(roll.exit_code, 2);
  EXPECT_NE(roll.output.find("roll"), std::string::npos) << roll.output;
  const ToolRun grid = Tool(base + " --attitude 0,0,0 --camera-pitch -90 --grid 5");
  EXPECT_EQ(grid.exit_code, 2);
  EXPECT_NE(grid.output.find("--grid"), std::string::npos) << grid.output;
  Write("small.cahvor", "Dimensions = 32 24\nC = 0 0 0\nA = 0 0 1\nH = 25 0 16\nV = 0 25 12\n");
  const ToolRun size =
      Tool("palace_slad --range " + Path("flat.pfm") + " --model " + Path("small.cahvor") +
           " --attitude 0,0,0 --camera-pitch -90 -o " + Path("o"));
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_NE(size.output.find("64x48"), std::string::npos) << size.output;
  const ToolRun none =
      Tool("palace_slad --range " + Path("none.pfm") + " --model " + Path("l.cahvor") +
           " --attitude 0,0,0 --camera-pitch -90 -o " + Path("o"));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("none.pfm"), std::string::npos) << none.output;
}

}  // namespace
