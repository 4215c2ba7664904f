// The random parking lot and the thesis-figure scenes, checked against their own geometry:
// the largest clear disk is measured on a fine grid, not taken from the generator's word.
#include "palace/sim/lot_generator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "palace/core/frames.hpp"
#include "worlds_dir.hpp"

namespace palace::sim {
namespace {

using test::kWorldsDir;

// Distance from p to an oriented box's footprint (0 inside).
double FootprintDistance(const BoxSpec& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - b.center_ne_m;
  const double c = std::cos(b.heading_rad), s = std::sin(b.heading_rad);
  const double along = std::abs(c * d.x() + s * d.y()) - 0.5 * b.size_m.x();
  const double across = std::abs(-s * d.x() + c * d.y()) - 0.5 * b.size_m.y();
  return Eigen::Vector2d(std::max(along, 0.0), std::max(across, 0.0)).norm();
}

// Clearance (distance to the nearest car or box) on demand, with obstacles bucketed in cells.
class ClearanceMap {
 public:
  explicit ClearanceMap(const World& w) {
    for (const auto* list : {&w.cars, &w.boxes}) {
      for (const auto& b : *list) {
        const double r = 0.5 * b.size_m.head<2>().norm();
        for (int i = Cell(b.center_ne_m.x() - r); i <= Cell(b.center_ne_m.x() + r); ++i) {
          for (int j = Cell(b.center_ne_m.y() - r); j <= Cell(b.center_ne_m.y() + r); ++j)
            m_cells[{i, j}].push_back(b);
        }
      }
    }
  }
  // Exact when the nearest obstacle is within kReach; kReach otherwise.
  double At(const Eigen::Vector2d& p) const {
    double best = kReach;
    const int i0 = Cell(p.x()), j0 = Cell(p.y());
    const int n = static_cast<int>(std::ceil(kReach / kCell));
    for (int i = i0 - n; i <= i0 + n; ++i) {
      for (int j = j0 - n; j <= j0 + n; ++j) {
        const auto it = m_cells.find({i, j});
        if (it == m_cells.end()) continue;
        for (const auto& b : it->second)
          best = std::min(best, FootprintDistance(b, p));
      }
    }
    return best;
  }
  static constexpr double kReach = 4.0;

 private:
  static constexpr double kCell = 2.0;
  static int Cell(double x) { return static_cast<int>(std::floor(x / kCell)); }
  std::map<std::pair<int, int>, std::vector<BoxSpec>> m_cells;
};

struct Excluded {
  Eigen::Vector2d center_ne_m;
  double radius_m;
};

// Diameter of the largest clear disk centred on a grid point of the square |n|, |e| ≤ half_m
// (step 2 cm: it undershoots the true disk by at most 2·√2·1 cm), skipping centres in `skip`.
double LargestClearDiameter(const World& w, double half_m, const std::vector<Excluded>& skip) {
  const ClearanceMap map(w);
  const double step = 0.02;
  double best = 0;
  for (double n = -half_m; n <= half_m; n += step) {
    for (double e = -half_m; e <= half_m; e += step) {
      const Eigen::Vector2d p(n, e);
      const bool skipped = std::any_of(skip.begin(), skip.end(), [&](const Excluded& x) {
        return (p - x.center_ne_m).norm() < x.radius_m;
      });
      if (!skipped) best = std::max(best, map.At(p));
    }
  }
  return 2 * best;
}

LotOptions Options(std::uint32_t seed, int safe_areas, double spacing_m) {
  LotOptions o;
  o.seed = seed;
  o.safe_areas = safe_areas;
  o.obstacle_spacing_m = spacing_m;
  o.field_size_m = 50;
  return o;
}

GeneratedLot Generate(const LotOptions& o) {
  auto lot = GenerateParkingLot(o);
  EXPECT_TRUE(lot) << lot.error().message;
  return lot ? *lot : GeneratedLot{};
}

// The left camera's pixel of a world point, for a pinhole with the default rig's 520 px focal
// length at the body point (the 0.5 m offset to the left camera is far inside the margins).
Eigen::Vector3d PixelAndDepth(const ViewpointSpec& v, const Eigen::Vector3d& p_ned) {
  const Eigen::Matrix3d R = RInertialFromBody(v.attitude) * RBodyFromCamera(v.camera_pitch_rad);
  const Eigen::Vector3d p_camera = R.transpose() * (p_ned - v.position_ned_m);
  return {520 * p_camera.x() / p_camera.z() + 319.5, 520 * p_camera.y() / p_camera.z() + 239.5,
          p_camera.z()};
}

bool InImage(const Eigen::Vector3d& q, double margin_px) {
  return q.z() > 0 && q.x() >= margin_px && q.x() <= 639 - margin_px && q.y() >= margin_px &&
         q.y() <= 479 - margin_px;
}

// Where the ray through pixel (x, y) meets the ground.
Eigen::Vector2d GroundPoint(const ViewpointSpec& v, double x, double y) {
  const Eigen::Matrix3d R = RInertialFromBody(v.attitude) * RBodyFromCamera(v.camera_pitch_rad);
  const Eigen::Vector3d ray = R * Eigen::Vector3d((x - 319.5) / 520, (y - 239.5) / 520, 1.0);
  const Eigen::Vector3d hit = v.position_ned_m - (v.position_ned_m.z() / ray.z()) * ray;
  return hit.head<2>();
}

TEST(LotGenerator, SameSeedSameWorldOtherSeedOtherWorld) {
  const std::string a = ToYaml(Generate(Options(7, 2, 1.3)).world);
  EXPECT_EQ(a, ToYaml(Generate(Options(7, 2, 1.3)).world));
  EXPECT_NE(a, ToYaml(Generate(Options(8, 2, 1.3)).world));
}

TEST(LotGenerator, RoundTripsThroughYaml) {
  const GeneratedLot lot = Generate(Options(3, 2, 1.3));
  const std::string yaml = ToYaml(lot.world);
  auto again = ParseWorld(yaml, "lot");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(ToYaml(*again), yaml);
  EXPECT_EQ(again->cars.size(), lot.world.cars.size());
  EXPECT_LT(yaml.size(), 100000u);  // a 50 m field
}

TEST(LotGenerator, WorldIsValidWithHazardsAndLines) {
  const GeneratedLot lot = Generate(Options(11, 1, 1.3));
  EXPECT_TRUE(ValidateWorld(lot.world));
  EXPECT_GT(lot.world.cars.size(), 50u);
  EXPECT_GT(lot.world.boxes.size(), 10u);
  EXPECT_GT(lot.world.lines.size(), 50u);
  EXPECT_DOUBLE_EQ(lot.world.lighting.level, 0.8);
  EXPECT_DOUBLE_EQ(lot.largest_gap_m, 1.3);
  // Every hazard far above §4.1.3's 0.15 m roughness limit.
  for (const auto& c : lot.world.cars) {
    EXPECT_GE(c.size_m.z(), 1.3);
    EXPECT_LE(c.size_m.z(), 1.8);
  }
  for (const auto& b : lot.world.boxes)
    EXPECT_GE(b.size_m.z(), 0.4);
}

TEST(LotGenerator, NominalViewpointLooksAtTheViewCentreFrom12m) {
  LotOptions o = Options(4, 1, 1.3);
  o.view_center_ne_m = {3.0, -2.0};
  const GeneratedLot lot = Generate(o);
  const ViewpointSpec* v = FindViewpoint(lot.world, "nominal");
  ASSERT_NE(v, nullptr);
  EXPECT_DOUBLE_EQ(v->position_ned_m.z(), -12.0);
  EXPECT_NEAR(v->camera_pitch_rad, DegToRad(-60), 1e-12);
  EXPECT_NEAR(v->position_ned_m.x(), 3.0 - 12 * std::tan(DegToRad(30)), 1e-3);
  EXPECT_LT((GroundPoint(*v, 319.5, 239.5) - o.view_center_ne_m).norm(), 2e-3);
}

TEST(LotGenerator, SafeAreasLieInThePlacementDiskAndApart) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    LotOptions o = Options(seed, 3, 1.3);
    o.view_center_ne_m = {2.0, 1.0};
    const GeneratedLot lot = Generate(o);
    ASSERT_EQ(lot.safe_areas.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const SafeAreaTruth& a = lot.safe_areas[i];
      EXPECT_DOUBLE_EQ(a.diameter_m, 6.0);
      EXPECT_LE((a.center_ne_m - o.view_center_ne_m).norm(), o.placement_radius_m + 1e-3);
      for (std::size_t j = 0; j < i; ++j) {
        // Not overlapping, and a lander base apart edge to edge.
        EXPECT_GE((a.center_ne_m - lot.safe_areas[j].center_ne_m).norm(), 6.0 + 3.0) << seed;
      }
    }
  }
}

TEST(LotGenerator, NoObstacleIntersectsACarvedArea) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const GeneratedLot lot = Generate(Options(seed, 3, 1.3));
    for (const auto& a : lot.safe_areas) {
      for (const auto* list : {&lot.world.cars, &lot.world.boxes}) {
        for (const auto& b : *list)
          ASSERT_GT(FootprintDistance(b, a.center_ne_m), 0.5 * a.diameter_m) << seed;
      }
      EXPECT_GT(ClearanceMap(lot.world).At(a.center_ne_m), 3.0);
    }
  }
}

TEST(LotGenerator, OneSeedOneFieldWhateverTheSafeAreas) {
  const GeneratedLot none = Generate(Options(9, 0, 1.3));
  const GeneratedLot three = Generate(Options(9, 3, 1.3));
  EXPECT_LT(three.world.cars.size() + three.world.boxes.size(),
            none.world.cars.size() + none.world.boxes.size());
  const std::string all = ToYaml(none.world);
  for (const auto& c : three.world.cars) {
    std::ostringstream s;
    s << "center_ne_m: [" << c.center_ne_m.x() << ", " << c.center_ne_m.y() << "]";
    EXPECT_NE(all.find(s.str()), std::string::npos) << s.str();
  }
}

// Fig. 4.17's range: 80–120 % of the lander base, and the nominal 1.3 m.
class LotSpacing : public ::testing::TestWithParam<double> {};

TEST_P(LotSpacing, LargestClearDiskIsTheSpacing) {
  const double spacing_m = GetParam();
  const GeneratedLot lot = Generate(Options(21, 0, spacing_m));
  EXPECT_DOUBLE_EQ(lot.largest_gap_m, spacing_m);
  const double measured_m = LargestClearDiameter(lot.world, 10.0, {});
  std::cout << "spacing " << spacing_m << " m: largest clear disk " << measured_m << " m ("
            << 100 * (measured_m / spacing_m - 1) << " %)\n";
  EXPECT_NEAR(measured_m, spacing_m, 0.05 * spacing_m);
  // Fig. 4.17's dividing line: below 100 % of the base no site anywhere, above it the aisles.
  if (spacing_m < 3.0) {
    EXPECT_LT(measured_m, 3.0);
  } else {
    EXPECT_GT(measured_m, 3.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Spacings, LotSpacing, ::testing::Values(1.3, 2.4, 2.91, 3.09, 3.6));

TEST(LotGenerator, LargestGapOutsideTheCarvedAreasIsTheSpacing) {
  const GeneratedLot lot = Generate(Options(5, 2, 1.3));
  std::vector<Excluded> skip;
  // A carved hole reaches a removed obstacle's size (≤ 5 m) beyond its disk.
  for (const auto& a : lot.safe_areas)
    skip.push_back({a.center_ne_m, 0.5 * a.diameter_m + 5.0 + 2 * 1.3});
  const double measured_m = LargestClearDiameter(lot.world, 15.0, skip);
  std::cout << "with 2 safe areas, outside them: largest clear disk " << measured_m << " m\n";
  EXPECT_NEAR(measured_m, 1.3, 0.05 * 1.3);
  EXPECT_GE(LargestClearDiameter(lot.world, 10.0, {}), 6.0);  // the carved areas themselves
}

struct BadOptions {
  const char* option;
  LotOptions options;
};

std::vector<BadOptions> BadOptionCases() {
  std::vector<BadOptions> cases;
  auto add = [&](const char* name, auto change) {
    LotOptions o;
    change(o);
    cases.push_back({name, o});
  };
  add("safe_areas", [](LotOptions& o) { o.safe_areas = 7; });
  add("safe_areas", [](LotOptions& o) { o.safe_areas = -1; });
  add("lander_base_m", [](LotOptions& o) { o.lander_base_m = 0; });
  add("obstacle_spacing_m",
      [](LotOptions& o) { o.obstacle_spacing_m = std::numeric_limits<double>::quiet_NaN(); });
  add("obstacle_spacing_m", [](LotOptions& o) { o.obstacle_spacing_m = -1; });
  add("safe_area_diameter_m", [](LotOptions& o) { o.safe_area_diameter_m = 1.2; });
  add("field_size_m", [](LotOptions& o) { o.field_size_m = 5; });
  add("field_size_m", [](LotOptions& o) { o.field_size_m = 1e5; });
  add("placement_radius_m", [](LotOptions& o) { o.placement_radius_m = -1; });
  add("placement_radius_m", [](LotOptions& o) { o.view_center_ne_m = {40.0, 0.0}; });
  add("view_center_ne_m",
      [](LotOptions& o) { o.view_center_ne_m.x() = std::numeric_limits<double>::infinity(); });
  add("lighting_level", [](LotOptions& o) { o.lighting_level = 1.5; });
  add("car_fraction", [](LotOptions& o) { o.car_fraction = 2; });
  add("safe_areas", [](LotOptions& o) {  // six areas 9 m apart cannot fit within 5 m
    o.safe_areas = 6;
    o.placement_radius_m = 5;
  });
  return cases;
}

class LotBadOptions : public ::testing::TestWithParam<BadOptions> {};

TEST_P(LotBadOptions, AreRefusedNamingTheOption) {
  auto lot = GenerateParkingLot(GetParam().options);
  ASSERT_FALSE(lot);
  EXPECT_EQ(lot.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(lot.error().message.rfind(std::string(GetParam().option) + ": ", 0), 0u)
      << lot.error().message;
}

INSTANTIATE_TEST_SUITE_P(Cases, LotBadOptions, ::testing::ValuesIn(BadOptionCases()));

// --- Thesis scenes ---------------------------------------------------------------------------

// Centres of the clearings where a disk of `diameter_m` fits, within the nominal view's ground
// footprint: connected groups of grid points (10 cm) with that clearance.
std::vector<Eigen::Vector2d> Clearings(const World& w, const ViewpointSpec& v, double diameter_m) {
  const ClearanceMap map(w);
  const double step = 0.1;
  const int n = 400;  // a 40 m square around the optical axis's ground point
  const Eigen::Vector2d origin = GroundPoint(v, 319.5, 239.5) - Eigen::Vector2d(20, 20);
  std::vector<int> label(n * n, -1);
  auto clear = [&](int i, int j) {
    const Eigen::Vector2d p = origin + step * Eigen::Vector2d(i, j);
    return InImage(PixelAndDepth(v, {p.x(), p.y(), 0.0}), 0) && map.At(p) >= 0.5 * diameter_m;
  };
  std::vector<Eigen::Vector2d> centres;
  for (int start = 0; start < n * n; ++start) {
    if (label[start] >= 0 || !clear(start / n, start % n)) continue;
    std::vector<int> stack = {start};
    label[start] = static_cast<int>(centres.size());
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int count = 0;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      sum += origin + step * Eigen::Vector2d(k / n, k % n);
      ++count;
      for (const auto& [di, dj] :
           {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int i = k / n + di, j = k % n + dj;
        if (i < 0 || j < 0 || i >= n || j >= n || label[i * n + j] >= 0 || !clear(i, j)) continue;
        label[i * n + j] = label[start];
        stack.push_back(i * n + j);
      }
    }
    centres.push_back(sum / count);
  }
  return centres;
}

World Scene(const std::string& name) {
  auto w = ThesisScene(name);
  EXPECT_TRUE(w) << w.error().message;
  return w ? *w : World{};
}

TEST(ThesisScene, EveryNameGivesAValidWorldWithAViewpoint) {
  EXPECT_EQ(ThesisSceneNames(),
            (std::vector<std::string>{"fig2_6", "fig4_4", "fig4_11", "fig4_13", "fig4_14"}));
  for (const auto& name : ThesisSceneNames()) {
    const World w = Scene(name);
    EXPECT_TRUE(ValidateWorld(w)) << name;
    EXPECT_FALSE(w.viewpoints.empty()) << name;
    EXPECT_EQ(w.name, "thesis_" + name);
    EXPECT_FALSE(ThesisSceneCaption(name).empty());
  }
  auto bad = ThesisScene("fig9_9");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("unknown thesis scene 'fig9_9'"), std::string::npos);
}

TEST(ThesisScene, CommittedFilesAreWhatThesisSceneMakes) {
  for (const auto& name : ThesisSceneNames()) {
    const std::string path = kWorldsDir + "/thesis_" + name + ".yaml";
    auto file = ReadWorld(path);
    ASSERT_TRUE(file) << file.error().message;
    auto made = ParseWorld(ToYaml(Scene(name)), name);
    ASSERT_TRUE(made) << made.error().message;
    EXPECT_EQ(ToYaml(*file), ToYaml(*made)) << path << " is stale: palace_world thesis " << name;
    std::ifstream in(path);
    std::string first_line;
    std::getline(in, first_line);
    EXPECT_EQ(first_line.rfind("# made by: palace_world thesis " + name, 0), 0u) << first_line;
  }
}

TEST(ThesisScene, Fig4_4BoxIs12mAwayInTheUpperMiddle) {
  const World w = Scene("fig4_4");
  ASSERT_EQ(w.boxes.size(), 2u);
  const ViewpointSpec& v = w.viewpoints.at(0);
  EXPECT_DOUBLE_EQ(v.position_ned_m.z(), -10.0);
  EXPECT_NEAR(v.camera_pitch_rad, DegToRad(-60), 1e-12);
  const BoxSpec& box = w.boxes[0];
  EXPECT_NEAR(box.size_m.z(), 0.45, 1e-12);
  const Eigen::Vector3d top(box.center_ne_m.x(), box.center_ne_m.y(), -box.size_m.z());
  EXPECT_NEAR((top - v.position_ned_m).norm(), 12.0, 0.5);
  const Eigen::Vector3d q = PixelAndDepth(v, top);
  EXPECT_LT(std::abs(q.x() - 319.5), 40);
  EXPECT_GT(q.y(), 120);
  EXPECT_LT(q.y(), 239.5);
  const BoxSpec& side = w.boxes[1];
  const Eigen::Vector3d q_side = PixelAndDepth(v, {side.center_ne_m.x(), side.center_ne_m.y(), 0});
  EXPECT_TRUE(InImage(q_side, 20));
  EXPECT_GT(std::abs(q_side.x() - 319.5), 160);  // on the side
}

TEST(ThesisScene, Fig4_11LooksStraightDownAtTheBoxFrom10To30m) {
  const World w = Scene("fig4_11");
  ASSERT_EQ(w.boxes.size(), 1u);
  ASSERT_EQ(w.viewpoints.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const ViewpointSpec& v = w.viewpoints[i];
    EXPECT_DOUBLE_EQ(v.position_ned_m.z(), -(10.0 + 5.0 * static_cast<double>(i)));
    EXPECT_NEAR(v.camera_pitch_rad, DegToRad(-90), 1e-12);
    const Eigen::Vector3d q = PixelAndDepth(v, {0, 0, -w.boxes[0].size_m.z()});
    EXPECT_LT((q.head<2>() - Eigen::Vector2d(319.5, 239.5)).norm(), 1.0);
  }
}

TEST(ThesisScene, Fig4_13HasNoSafeSiteInView) {
  const World w = Scene("fig4_13");
  const ViewpointSpec& v = w.viewpoints.at(0);
  // The field covers the whole image: its corners see obstacle field, not open asphalt.
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, std::pair{639.0, 0.0}, std::pair{0.0, 479.0},
                             std::pair{639.0, 479.0}}) {
    const Eigen::Vector2d g = GroundPoint(v, x, y);
    EXPECT_LT(g.cwiseAbs().maxCoeff(), 20.0 - 2.0) << x << " " << y;
  }
  EXPECT_TRUE(Clearings(w, v, 3.0).empty());
  EXPECT_TRUE(w.cars.empty());  // a field of boxes, as §4.1.3's
}

TEST(ThesisScene, Fig4_14HasThreeSeparateSafeAreasInView) {
  const World w = Scene("fig4_14");
  const std::vector<Eigen::Vector2d> clearings = Clearings(w, w.viewpoints.at(0), 5.8);
  ASSERT_EQ(clearings.size(), 3u);
  for (const auto& c : clearings)
    EXPECT_TRUE(InImage(PixelAndDepth(w.viewpoints[0], {c.x(), c.y(), 0.0}), 60));
  // The same field as Fig. 4.13 with boxes removed.
  const World none = Scene("fig4_13");
  EXPECT_LT(w.boxes.size(), none.boxes.size());
  EXPECT_EQ(w.lines.size(), none.lines.size());
}

TEST(ThesisScene, Fig2_6HasOneClearLandingSpotInView) {
  const World w = Scene("fig2_6");
  EXPECT_GT(w.cars.size(), 50u);
  const std::vector<Eigen::Vector2d> clearings = Clearings(w, w.viewpoints.at(0), 5.8);
  ASSERT_EQ(clearings.size(), 1u);
  EXPECT_TRUE(InImage(PixelAndDepth(w.viewpoints[0], {clearings[0].x(), clearings[0].y(), 0}), 60));
}

}  // namespace
}  // namespace palace::sim
