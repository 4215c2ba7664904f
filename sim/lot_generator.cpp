#include "palace/sim/lot_generator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "deterministic_random.hpp"

namespace palace::sim {
namespace {

using Rng = internal::DeterministicRandom;

// x rounded to 1/per_unit (division last, so 0.175 comes out as the double nearest 0.175).
double Round(double x, double per_unit) {
  return std::round(x * per_unit) / per_unit;
}

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

Unexpected Bad(const std::string& option, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, option + ": " + what);
}

Status CheckRange(const std::string& option, double x, double lo, double hi) {
  if (!std::isfinite(x) || x < lo || x > hi) {
    return Bad(option, "must be in [" + Num(lo) + ", " + Num(hi) + "], got " + Num(x));
  }
  return Status::Ok();
}

constexpr int kMaxSafeAreas = 6;
constexpr double kMaxFieldM = 400.0;  // ~25 000 obstacles: beyond that the YAML gets unwieldy
constexpr double kGroundMarginM = 30.0;

Status ValidateOptions(const LotOptions& o) {
  if (o.safe_areas < 0 || o.safe_areas > kMaxSafeAreas) {
    return Bad("safe_areas", "must be in [0, 6], got " + std::to_string(o.safe_areas));
  }
  PALACE_RETURN_IF_ERROR(CheckRange("lander_base_m", o.lander_base_m, 0.1, 20.0));
  PALACE_RETURN_IF_ERROR(CheckRange("obstacle_spacing_m", o.obstacle_spacing_m, 0.2, 20.0));
  PALACE_RETURN_IF_ERROR(CheckRange("field_size_m", o.field_size_m, 10.0, kMaxFieldM));
  PALACE_RETURN_IF_ERROR(
      CheckRange("safe_area_diameter_m", o.safe_area_diameter_m, 0.2, 0.5 * o.field_size_m));
  if (!(o.safe_area_diameter_m > o.obstacle_spacing_m)) {
    return Bad("safe_area_diameter_m", "must be > obstacle_spacing_m (" +
                                           Num(o.obstacle_spacing_m) + "), got " +
                                           Num(o.safe_area_diameter_m));
  }
  PALACE_RETURN_IF_ERROR(
      CheckRange("placement_radius_m", o.placement_radius_m, 0.0, 0.5 * o.field_size_m));
  if (!o.view_center_ne_m.allFinite()) return Bad("view_center_ne_m", "must be finite");
  PALACE_RETURN_IF_ERROR(CheckRange("lighting_level", o.lighting_level, 0.0, 1.0));
  PALACE_RETURN_IF_ERROR(CheckRange("car_fraction", o.car_fraction, 0.0, 1.0));
  PALACE_RETURN_IF_ERROR(
      CheckRange("ground_texture_m_per_px", o.ground_texture_m_per_px, 1e-4, 10.0));
  const double reach_m = o.view_center_ne_m.cwiseAbs().maxCoeff() + o.placement_radius_m +
                         0.5 * o.safe_area_diameter_m;
  if (o.safe_areas > 0 && reach_m > 0.5 * o.field_size_m) {
    return Bad("placement_radius_m",
               "safe areas reach " + Num(reach_m) + " m from the origin (view_center_ne_m + " +
                   "placement_radius_m + safe_area_diameter_m / 2), beyond the field's half " +
                   "size " + Num(0.5 * o.field_size_m) + " m");
  }
  return Status::Ok();
}

// Gaps inside a row: at most 20 % of the aisle (so they widen the largest clear disk by at most
// 2 %) and well below the lander base.
struct GapRange {
  double lo_m;
  double hi_m;
};

GapRange InRowGaps(const LotOptions& o) {
  const double hi = std::min(0.2 * o.obstacle_spacing_m, 0.6 * o.lander_base_m);
  return {0.25 * hi, hi};
}

// One slot of a row: the row spans north ∈ [south_m, south_m + depth_m]; the slot spans
// east ∈ [west_m, west_m + width_m].
struct Slot {
  double south_m;
  double depth_m;
  double west_m;
  double width_m;
};

void AddCar(const Slot& s, Rng& rng, World* w) {
  BoxSpec car;
  car.center_ne_m = {s.south_m + 0.5 * s.depth_m, s.west_m + 0.5 * s.width_m};
  // Nose in or nose out: the same box today, a different car once cars get shapes.
  car.heading_rad = rng.Below(2) == 0 ? 0.0 : kPi;
  car.size_m = {s.depth_m, s.width_m, Round(rng.Uniform(1.3, 1.8), 100.0)};
  car.albedo = Round(rng.Uniform(0.1, 0.85), 100.0);
  w->cars.push_back(car);
}

// Two or three boxes stacked north, flush with both row edges, separated by in-row gaps.
void AddBoxes(const Slot& s, const GapRange& gaps, Rng& rng, World* w) {
  const int count = 2 + rng.Below(2);
  const double gap_m = Round(rng.Uniform(gaps.lo_m, gaps.hi_m), 1000.0);
  const double length_m = Round((s.depth_m - (count - 1) * gap_m) / count, 1000.0);
  const double pitch_m = count > 1 ? (s.depth_m - length_m) / (count - 1) : 0.0;
  for (int i = 0; i < count; ++i) {
    BoxSpec box;
    box.center_ne_m = {s.south_m + 0.5 * length_m + i * pitch_m, s.west_m + 0.5 * s.width_m};
    box.size_m = {length_m, s.width_m, Round(rng.Uniform(0.4, 1.2), 100.0)};
    box.albedo = Round(rng.Uniform(0.3, 0.9), 100.0);
    w->boxes.push_back(box);
  }
}

// A row of slots from the west edge of the field to the east edge, a painted stall line in
// every gap.
void AddRow(double south_m, double depth_m, const LotOptions& o, Rng& rng, World* w) {
  const double half_m = 0.5 * o.field_size_m;
  const GapRange gaps = InRowGaps(o);
  double west_m = -half_m;
  bool first = true;
  for (;;) {
    const bool car = rng.Unit() < o.car_fraction;
    const double width_m = Round(car ? rng.Uniform(1.7, 2.0) : rng.Uniform(1.0, 2.2), 1000.0);
    const double gap_m = Round(rng.Uniform(gaps.lo_m, gaps.hi_m), 1000.0);
    const double start_m = first ? west_m : west_m + gap_m;
    if (start_m + width_m > half_m) break;
    if (!first) {
      const double line_e_m = west_m + 0.5 * gap_m;
      w->lines.push_back({{south_m, line_e_m}, {south_m + depth_m, line_e_m}, 0.1, 0.0, 0.85});
    }
    const Slot slot{south_m, depth_m, start_m, width_m};
    if (car) {
      AddCar(slot, rng, w);
    } else {
      AddBoxes(slot, gaps, rng, w);
    }
    west_m = start_m + width_m;
    first = false;
  }
}

// Rows from the south edge of the field northwards, aisles of exactly the spacing between.
void AddField(const LotOptions& o, Rng& rng, World* w) {
  const double half_m = 0.5 * o.field_size_m;
  double south_m = -half_m;
  for (;;) {
    const double depth_m = Round(rng.Uniform(4.2, 5.0), 1000.0);
    if (south_m + depth_m > half_m) break;
    AddRow(south_m, depth_m, o, rng, w);
    south_m += depth_m + o.obstacle_spacing_m;
  }
}

// Distance from p to the footprint of an oriented box (0 inside).
double FootprintDistance(const BoxSpec& b, const Eigen::Vector2d& p_ne_m) {
  const Eigen::Vector2d d = p_ne_m - b.center_ne_m;
  const double c = std::cos(b.heading_rad), s = std::sin(b.heading_rad);
  const double along = std::abs(c * d.x() + s * d.y()) - 0.5 * b.size_m.x();
  const double across = std::abs(-s * d.x() + c * d.y()) - 0.5 * b.size_m.y();
  return Eigen::Vector2d(std::max(along, 0.0), std::max(across, 0.0)).norm();
}

// A uniform point in the disk (rejection from the square: no trigonometry, so no libm
// differences between platforms). The two draws are statements of their own: the order in
// which a call's arguments are evaluated is the compiler's (GCC: the last first on x86-64, the
// first first on aarch64), and in one call they gave aarch64 another lot from the same seed.
// y is drawn first, as the x86-64 builds always did.
Eigen::Vector2d PointInDisk(const Eigen::Vector2d& center, double radius_m, Rng& rng) {
  for (;;) {
    const double y = rng.Uniform(-1.0, 1.0);
    const double x = rng.Uniform(-1.0, 1.0);
    const Eigen::Vector2d u(x, y);
    if (u.squaredNorm() <= 1.0) return center + radius_m * u;
  }
}

// Areas at least a lander base apart, edge to edge: touching disks would merge into one
// clearing and the count of Figs 4.13–4.16 would be wrong.
double SafeAreaDistance(const LotOptions& o) {
  return o.safe_area_diameter_m + o.lander_base_m;
}

Expected<std::vector<SafeAreaTruth>> PlaceSafeAreas(const LotOptions& o, Rng& rng) {
  constexpr int kRestarts = 200, kTriesPerArea = 500;
  const double min_distance_m = SafeAreaDistance(o);
  for (int restart = 0; restart < kRestarts; ++restart) {
    std::vector<SafeAreaTruth> areas;
    for (int tries = 0; tries < kTriesPerArea && static_cast<int>(areas.size()) < o.safe_areas;
         ++tries) {
      const Eigen::Vector2d c = PointInDisk(o.view_center_ne_m, o.placement_radius_m, rng);
      const SafeAreaTruth a{{Round(c.x(), 1000.0), Round(c.y(), 1000.0)}, o.safe_area_diameter_m};
      const bool clear = std::all_of(areas.begin(), areas.end(), [&](const SafeAreaTruth& b) {
        return (a.center_ne_m - b.center_ne_m).norm() >= min_distance_m;
      });
      if (clear) areas.push_back(a);
    }
    if (static_cast<int>(areas.size()) == o.safe_areas) return areas;
  }
  return Bad("safe_areas", "cannot place " + std::to_string(o.safe_areas) + " areas of diameter " +
                               Num(o.safe_area_diameter_m) + " m, centres " + Num(min_distance_m) +
                               " m apart (diameter + lander base), within " +
                               Num(o.placement_radius_m) +
                               " m of view_center_ne_m: raise placement_radius_m");
}

void Carve(const std::vector<SafeAreaTruth>& areas, std::vector<BoxSpec>* obstacles) {
  std::erase_if(*obstacles, [&](const BoxSpec& b) {
    return std::any_of(areas.begin(), areas.end(), [&](const SafeAreaTruth& a) {
      return FootprintDistance(b, a.center_ne_m) <= 0.5 * a.diameter_m;
    });
  });
}

// --- Thesis scenes -------------------------------------------------------------------------

constexpr double kNominalHeightM = 12.0;          // §4.1.3
constexpr double kNominalCameraPitchDeg = -60.0;  // 30° from vertical
constexpr double kThesisFieldM = 40.0;            // covers the 12 m view with margin
constexpr double kThesisLighting = 0.8;           // §4.1.3: 80 % of the maximum

World FlatGround(const std::string& name, int texture_seed) {
  World w;
  w.name = name;
  w.ground.size_m = {100.0, 100.0};
  w.ground.texture_seed = texture_seed;
  w.lighting.level = kThesisLighting;
  return w;
}

BoxSpec TestBox(const Eigen::Vector2d& center_ne_m, const Eigen::Vector3d& size_m, double albedo) {
  BoxSpec b;
  b.center_ne_m = center_ne_m;
  b.size_m = size_m;
  b.albedo = albedo;
  return b;
}

// Fig. 4.4: hovering at 10 m, cameras 30° from vertical, a 45 cm box 7 m ahead (12.2 m from
// the camera, 5° above the optical axis: the upper middle of the image), a second box on the
// right.
World Fig4_4() {
  World w = FlatGround("thesis_fig4_4", 44);
  w.boxes.push_back(TestBox({0.0, 0.0}, {0.5, 0.5, 0.45}, 0.7));
  w.boxes.push_back(TestBox({-2.0, 5.0}, {0.4, 0.4, 0.3}, 0.6));
  ViewpointSpec v;
  v.name = "nominal";
  v.position_ned_m = {-7.0, 0.0, -10.0};
  v.camera_pitch_rad = DegToRad(kNominalCameraPitchDeg);
  w.viewpoints.push_back(v);
  return w;
}

// Fig. 4.11: cameras straight down at a box from the 10–30 m range of §4.1.2.
World Fig4_11() {
  World w = FlatGround("thesis_fig4_11", 411);
  w.boxes.push_back(TestBox({0.0, 0.0}, {1.0, 1.0, 0.45}, 0.7));
  for (int height_m = 10; height_m <= 30; height_m += 5) {
    ViewpointSpec v;
    v.name = "alt_" + std::to_string(height_m) + "m";
    v.position_ned_m = {0.0, 0.0, -static_cast<double>(height_m)};
    v.camera_pitch_rad = DegToRad(-90.0);
    w.viewpoints.push_back(v);
  }
  return w;
}

LotOptions ThesisLotOptions(std::uint32_t seed, int safe_areas, double car_fraction) {
  LotOptions o;
  o.seed = seed;
  o.safe_areas = safe_areas;
  o.field_size_m = kThesisFieldM;
  o.car_fraction = car_fraction;
  o.lighting_level = kThesisLighting;
  return o;
}

// Seeds picked (by trying seeds in order) so that every safe area's centre lies at least
// 90 px inside the nominal image and Fig. 4.14's three areas are ≥ 9.5 m apart.
constexpr std::uint32_t kFig2_6Seed = 5;
constexpr std::uint32_t kFig4_13Seed = 2093;

Expected<World> LotScene(const std::string& name, std::uint32_t seed, int safe_areas,
                         double car_fraction) {
  auto lot = GenerateParkingLot(ThesisLotOptions(seed, safe_areas, car_fraction));
  if (!lot) return lot.error();
  lot->world.name = "thesis_" + name;
  return lot->world;
}

}  // namespace

ViewpointSpec LookingNorthAt(const std::string& name, const Eigen::Vector2d& target_ne_m,
                             double height_m, double camera_pitch_rad) {
  ViewpointSpec v;
  v.name = name;
  const double back_m = Round(height_m * std::tan(0.5 * kPi + camera_pitch_rad), 1000.0);
  v.position_ned_m = {target_ne_m.x() - back_m, target_ne_m.y(), -height_m};
  v.camera_pitch_rad = camera_pitch_rad;
  return v;
}

Expected<GeneratedLot> GenerateParkingLot(const LotOptions& o) {
  PALACE_RETURN_IF_ERROR(ValidateOptions(o));
  Rng rng(o.seed);
  GeneratedLot lot;
  World& w = lot.world;
  w.name = "lot_seed" + std::to_string(o.seed);
  w.ground.size_m = Eigen::Vector2d::Constant(o.field_size_m + 2 * kGroundMarginM);
  w.ground.texture_seed = 1 + static_cast<int>(rng.Bits() >> 2);
  w.ground.albedo = Round(rng.Uniform(0.3, 0.4), 100.0);
  w.lighting.level = o.lighting_level;
  w.ground.texture_image = o.ground_texture_image;
  w.ground.texture_m_per_px = o.ground_texture_m_per_px;
  // The field first, the safe areas after: one seed gives one field whatever safe_areas is,
  // so scenes with 0..6 areas differ only by the obstacles removed (as in Figs 4.13, 4.14).
  AddField(o, rng, &w);
  auto areas = PlaceSafeAreas(o, rng);
  if (!areas) return areas.error();
  lot.safe_areas = *areas;
  Carve(lot.safe_areas, &w.cars);
  Carve(lot.safe_areas, &w.boxes);
  w.viewpoints.push_back(LookingNorthAt("nominal", o.view_center_ne_m, kNominalHeightM,
                                        DegToRad(kNominalCameraPitchDeg)));
  lot.largest_gap_m = o.obstacle_spacing_m;
  PALACE_RETURN_IF_ERROR(ValidateWorld(w));
  return lot;
}

std::vector<std::string> ThesisSceneNames() {
  return {"fig2_6", "fig4_4", "fig4_11", "fig4_13", "fig4_14"};
}

std::string ThesisSceneCaption(const std::string& name) {
  if (name == "fig2_6")
    return "Fig. 2.6: a typical simulated parking lot with a clear landing spot";
  if (name == "fig4_4") {
    return "Fig. 4.4 (§4.1.2): hovering at 10 m, cameras 30° from vertical, a 45 cm box ~12 m "
           "from the camera and a second box on the side";
  }
  if (name == "fig4_11") {
    return "Fig. 4.11 (§4.1.2): cameras straight down at a box from 10, 15, 20, 25 and 30 m";
  }
  if (name == "fig4_13") {
    return "Fig. 4.13 (§4.1.3): obstacle field at 1.3 m spacing, no safe landing area";
  }
  if (name == "fig4_14") {
    return "Fig. 4.14 (§4.1.3): the Fig. 4.13 field with three safe landing areas carved out";
  }
  return "";
}

Expected<World> ThesisScene(const std::string& name) {
  if (name == "fig2_6") return LotScene(name, kFig2_6Seed, 1, LotOptions{}.car_fraction);
  if (name == "fig4_4") return Fig4_4();
  if (name == "fig4_11") return Fig4_11();
  // §4.1.3 moved and removed boxes: a field of boxes only, smaller than cars, so three carved
  // areas stay three clearings.
  if (name == "fig4_13") return LotScene(name, kFig4_13Seed, 0, 0.0);
  if (name == "fig4_14") return LotScene(name, kFig4_13Seed, 3, 0.0);
  std::string names;
  for (const auto& n : ThesisSceneNames())
    names += (names.empty() ? "" : ", ") + n;
  return MakeError(ErrorCode::kNotFound,
                   "unknown thesis scene '" + name + "' (expected one of: " + names + ")");
}

}  // namespace palace::sim
