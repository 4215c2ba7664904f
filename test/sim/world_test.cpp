#include "palace/sim/world.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>

#include "palace/core/frames.hpp"
#include "worlds_dir.hpp"

namespace palace::sim {
namespace {

using test::kWorldsDir;

TEST(World, ReadsTheBundledParkingLot) {
  auto w = ReadWorld(kWorldsDir + "/parking_lot.yaml");
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_EQ(w->name, "parking_lot");
  EXPECT_GE(w->cars.size(), 30u);
  EXPECT_EQ(w->boxes.size(), 6u);  // the 5–45 cm boxes of thesis §4.1.2
  EXPECT_NEAR(w->boxes.front().size_m.z(), 0.05, 1e-12);
  EXPECT_EQ(w->ramps.size(), 1u);
  EXPECT_NEAR(w->ramps[0].slope_rad, DegToRad(10), 1e-12);
  EXPECT_NEAR(w->lighting.level, 0.9, 1e-12);
  // Big enough for a 100 m spiral search.
  EXPECT_GE(w->ground.size_m.minCoeff(), 200.0);
}

TEST(World, RoundTripsThroughYaml) {
  auto w = ReadWorld(kWorldsDir + "/parking_lot.yaml");
  ASSERT_TRUE(w);
  auto again = ParseWorld(ToYaml(*w), "round trip");
  ASSERT_TRUE(again) << again.error().message;
  ASSERT_EQ(again->cars.size(), w->cars.size());
  EXPECT_LT((again->cars[7].center_ne_m - w->cars[7].center_ne_m).norm(), 1e-9);
  EXPECT_NEAR(again->cars[7].heading_rad, w->cars[7].heading_rad, 1e-9);
  EXPECT_NEAR(again->lighting.sun_azimuth_rad, w->lighting.sun_azimuth_rad, 1e-9);
  EXPECT_EQ(again->curbs.size(), w->curbs.size());
  EXPECT_NEAR(again->curbs[0].height_m, 0.15, 1e-12);
}

TEST(World, DefaultsWhenSectionsAreOmitted) {
  auto w = ParseWorld("name: empty\n", "empty.yaml");
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_TRUE(w->cars.empty());
  EXPECT_EQ(w->ground.size_m, Eigen::Vector2d(240, 240));
}

struct BadWorld {
  const char* yaml;
  const char* message;
};

// Printed by the expected message, so test names do not show pointer bytes.
void PrintTo(const BadWorld& c, std::ostream* os) {
  *os << c.message;
}

class WorldErrors : public ::testing::TestWithParam<BadWorld> {};

TEST_P(WorldErrors, NameTheField) {
  auto w = ParseWorld(GetParam().yaml, "lot.yaml");
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find(GetParam().message), std::string::npos) << w.error().message;
  EXPECT_EQ(w.error().message.rfind("lot.yaml", 0), 0u) << w.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, WorldErrors,
    ::testing::Values(
        BadWorld{"name: x\ntrees: []\n", "trees: unknown field"},
        BadWorld{"cars:\n  - {center_ne_m: [1, 2], colour: red}\n",
                 "cars[0].colour: unknown field"},
        BadWorld{"cars:\n  - {center_ne_m: [1, 2], size_m: [4, -1, 1]}\n",
                 "cars[0].size_m: element 1 must be finite and > 0"},
        BadWorld{"cars:\n  - {center_ne_m: [1]}\n", "cars[0].center_ne_m: must be a list of 2"},
        BadWorld{"cars:\n  - {heading_deg: 3}\n", "cars[0].center_ne_m: missing"},
        BadWorld{"boxes:\n  - {center_ne_m: [1, 2], heading_deg: north}\n",
                 "boxes[0].heading_deg: must be a number"},
        BadWorld{"lighting: {level: 1.5}\n", "lighting.level: must be in [0, 1]"},
        BadWorld{"lighting: {sun_elevation_deg: -5}\n", "lighting.sun_elevation_deg"},
        BadWorld{"ramps:\n  - {center_ne_m: [0, 0], slope_deg: 75}\n", "ramps[0].slope_deg"},
        BadWorld{"ramps:\n  - {center_ne_m: [0, 0]}\n", "ramps[0].slope_deg: missing"},
        BadWorld{"lines:\n  - {from_ne_m: [0, 0], to_ne_m: [0, 0]}\n", "lines[0].to_ne_m: equals"},
        BadWorld{"ground: {size_m: [50, 50]}\ncars:\n  - {center_ne_m: [80, 0]}\n",
                 "cars[0] lies outside the ground"},
        BadWorld{"cars: {a: 1}\n", "cars: must be a list"}, BadWorld{"[1, 2]\n", "not a map"},
        BadWorld{"name: [unclosed\n", "lot.yaml"},
        BadWorld{"boxes:\n  - {center_ne_m: [nan, 0]}\n", "boxes[0].center_ne_m: element 0"}));

// The bundled worlds on photographic ground name the shared aerial frames relative to their
// own folder; the path is resolved from there, survives a round trip, and a missing image is
// an error naming the field and the path.
TEST(World, SharedDataPhotographicGroundIsFoundFromTheWorldFilesFolder) {
  for (const char* name : {"parking_lot_aero1", "open_ground_aero3"}) {
    auto w = ReadWorld(kWorldsDir + "/" + name + ".yaml");
    ASSERT_TRUE(w) << w.error().message;
    const std::filesystem::path image = w->ground.texture_image;
    EXPECT_TRUE(image.is_absolute()) << image;
    EXPECT_TRUE(std::filesystem::is_regular_file(image)) << image;
    EXPECT_EQ(image.parent_path().filename(), "opencv_aero_pair");
    EXPECT_DOUBLE_EQ(w->ground.texture_m_per_px, 0.02);
    auto again = ParseWorld(ToYaml(*w), "round trip");
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(again->ground.texture_image, w->ground.texture_image);
  }
  auto missing = ParseWorld("ground: {texture_image: no_such.png}\n", "/tmp/lot.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("ground.texture_image: /tmp/no_such.png: no such image"),
            std::string::npos)
      << missing.error().message;
  auto scale = ParseWorld("ground: {texture_m_per_px: 0}\n", "lot.yaml");
  ASSERT_FALSE(scale);
  EXPECT_NE(scale.error().message.find("ground.texture_m_per_px"), std::string::npos)
      << scale.error().message;
}

TEST(World, MissingFileIsAnIoError) {
  auto w = ReadWorld("/nonexistent/lot.yaml");
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, ErrorCode::kIoError);
  EXPECT_NE(w.error().message.find("/nonexistent/lot.yaml"), std::string::npos);
}

}  // namespace
}  // namespace palace::sim
