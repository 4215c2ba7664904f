// Random parking lots and the scenes of the thesis's figures (thesis §4.1.2, §4.1.3).
//
// The SLAD experiments of §4.1.3 vary the number of safe landing areas (Figs 4.13, 4.14: safe
// areas made by removing obstacles from a field) and the obstacle spacing as a percentage of
// the lander base (Fig. 4.17: below 100 % there is no safe site). GenerateParkingLot builds
// such a field so that "obstacle spacing" means what SLAD tests: the diameter of the largest
// hazard-free disk between obstacles.
//
// Layout (inertial NED, ground at D = 0): rows running east, stacked north, separated by aisles
// exactly obstacle_spacing_m wide. A row is a sequence of slots of one depth (north extent);
// each slot holds one car (length = row depth) or two or three boxes stacked north, so both row
// edges are straight. Gaps inside a row (between slots, between stacked boxes) are 5–20 % of
// the spacing, so they widen the largest clear disk by at most 2 % (two gaps facing each other
// across an aisle: √(1 + 0.2²)). Hazards are tall: cars 1.3–1.8 m, boxes 0.4–1.2 m, far above
// the 0.15 m roughness limit. A square lattice of boxes would be wrong here: its diagonal gaps
// are √2 times its edge gaps.
//
// Safe areas are disks carved out of the field by removing every car and box that intersects
// them; their centres lie at least diameter + lander base apart, so they do not overlap and
// leave room for obstacles between them (touching disks would read as one clearing). Painted stall
// lines stay (paint is flat). The field is drawn before the safe areas: one seed gives one field
// whatever safe_areas is (Figs 4.13 and 4.14 differ only by the obstacles removed).
//
// Determinism: every random draw is taken from raw std::mt19937 output (whose sequence the
// standard fixes) with palace's own mapping to numbers, not std::uniform_*_distribution (whose
// algorithm differs between standard libraries). Same options → identical world on every
// platform.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

struct LotOptions {
  std::uint32_t seed = 1;
  int safe_areas = 1;                 // 0..6 clear areas carved out of the obstacle field
  double lander_base_m = 3.0;         // SLAD's minimum hazard-free diameter (§4.1.3)
  double obstacle_spacing_m = 1.3;    // aisle width: the largest clear disk in the field
  double safe_area_diameter_m = 6.0;  // diameter of each carved clear area (> spacing)
  double field_size_m = 90.0;         // square obstacle field centred on the origin
  double placement_radius_m = 7.0;    // safe-area centres lie within this of view_center_ne_m
  Eigen::Vector2d view_center_ne_m{0.0, 0.0};
  double lighting_level = 0.8;  // §4.1.3's nominal 80 %
  double car_fraction = 0.75;   // share of row slots holding a car; the rest hold boxes
  // A photograph for the ground (GroundSpec::texture_image; empty: the procedural texture).
  std::string ground_texture_image;
  double ground_texture_m_per_px = 0.02;
};

struct SafeAreaTruth {
  Eigen::Vector2d center_ne_m = Eigen::Vector2d::Zero();
  double diameter_m = 0.0;
};

struct GeneratedLot {
  World world;
  std::vector<SafeAreaTruth> safe_areas;
  // Diameter of the largest hazard-free disk in the field outside the safe areas: the aisle
  // width (the in-row gaps can add up to 2 %, see above).
  double largest_gap_m = 0.0;
};

// Checks the options (the message names the offending one: "safe_areas: must be in [0, 6],
// got 7") and builds the lot. The ground reaches 30 m beyond the field on every side (open
// asphalt: a view past the field's edge sees safe ground). The world passes ValidateWorld and
// has a viewpoint "nominal": 12 m above the ground, yaw 0 (looking north), θc = −60°, its
// optical axis meeting the ground at view_center_ne_m.
Expected<GeneratedLot> GenerateParkingLot(const LotOptions& options);

// The nominal viewpoint of §4.1.3 looking north at `target_ne_m` from `height_m` with camera
// pitch θc ∈ [−90°, 0): the body point sits height·tan(90° + θc) short of the target.
ViewpointSpec LookingNorthAt(const std::string& name, const Eigen::Vector2d& target_ne_m,
                             double height_m, double camera_pitch_rad);

// The scenes of the thesis's figures: "fig2_6" (a typical lot with a clear landing spot),
// "fig4_4" (§4.1.2: a 45 cm box ~12 m from the camera hovering at 10 m, θc = −60°, and a second
// box on the side), "fig4_11" (§4.1.2: cameras straight down at a box from 10, 15, 20, 25 and
// 30 m), "fig4_13" (§4.1.3: an obstacle field at 1.3 m spacing with no safe area) and
// "fig4_14" (the same field with three safe areas carved out). Each has its figure's camera
// as its first viewpoint.
Expected<World> ThesisScene(const std::string& name);
std::vector<std::string> ThesisSceneNames();
// One line describing a thesis scene ("" for an unknown name).
std::string ThesisSceneCaption(const std::string& name);

}  // namespace palace::sim
