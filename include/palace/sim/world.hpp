// The simulated world: a ground plane with a parking lot on it (thesis ch. 3–4 scenes).
//
// Frame: the inertial NED frame of docs/conventions.md, ground at D = 0, so heights above the
// ground are negative D. Positions are given as (north, east) metres; headings in the file are
// degrees clockwise from north (as a map reads), radians here.
//
// File form (YAML, data/worlds/*.yaml); every key is checked and an unknown one is an error
// naming its path (e.g. "cars[2].colour"):
//   name: string
//   ground:   {size_m: [north, east], texture_seed: int, albedo: 0..1,
//              texture_image: PATH, texture_m_per_px: M}
//             texture_image: a photograph of ground (any image OpenCV reads, taken as grey)
//             instead of the procedural texture, tiled across the ground with mirrored
//             repeats at texture_m_per_px (default 0.02); a relative path is from the world
//             file's folder. The truth (range, objects, safe ground) does not depend on it.
//   lighting: {level: 0..1, sun_azimuth_deg, sun_elevation_deg: 0..90}
//   lines:    [{from_ne_m: [n, e], to_ne_m: [n, e], width_m, albedo}]          painted lines
//   curbs:    [{from_ne_m, to_ne_m, width_m, height_m, albedo}]
//   cars:     [{center_ne_m, heading_deg, size_m: [length, width, height], albedo}]
//   boxes:    [{center_ne_m, heading_deg, size_m: [length, width, height], albedo}]
//   ramps:    [{center_ne_m, heading_deg, size_m: [length, width], slope_deg, albedo}]
//   low_texture: [{center_ne_m, heading_deg, size_m: [length, width], albedo}]   stereo holes
//   viewpoints: [{name, position_ned_m: [n, e, d], attitude_deg: [roll, pitch, yaw],
//                 camera_pitch_deg}]      named helicopter poses that reproduce a figure's view
// Lists may be omitted (empty); ground and lighting have defaults.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::sim {

struct GroundSpec {
  Eigen::Vector2d size_m{240.0, 240.0};  // north × east extent, centred on the origin
  int texture_seed = 1;
  double albedo = 0.35;            // asphalt
  std::string texture_image;       // empty: the procedural texture; else an absolute path
  double texture_m_per_px = 0.02;  // the photograph's scale on the ground
};

struct LightingSpec {
  double level = 1.0;  // 0..1: the thesis's 0–100 % lighting
  double sun_azimuth_rad = 2.356;
  double sun_elevation_rad = 0.87;
};

// A straight strip on the ground (painted line) or a raised one (curb, height_m > 0).
struct StripSpec {
  Eigen::Vector2d from_ne_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d to_ne_m = Eigen::Vector2d::Zero();
  double width_m = 0.12;
  double height_m = 0.0;
  double albedo = 0.85;
};

// An oriented box standing on the ground (a car or a test box of §4.1.2).
struct BoxSpec {
  Eigen::Vector2d center_ne_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  Eigen::Vector3d size_m{1.0, 1.0, 1.0};  // length (along heading), width, height
  double albedo = 0.5;
};

// A ramp rising along its heading from the ground to length·tan(slope) at its far end.
struct RampSpec {
  Eigen::Vector2d center_ne_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  Eigen::Vector2d size_m{6.0, 3.0};  // length, width
  double slope_rad = 0.17;
  double albedo = 0.4;
};

// A flat patch of uniform albedo: no texture, so stereo cannot match there (a hole).
struct PatchSpec {
  Eigen::Vector2d center_ne_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  Eigen::Vector2d size_m{4.0, 4.0};
  double albedo = 0.6;
};

// A named pose of the helicopter from which a scene is meant to be seen (a thesis figure's
// camera). position_ned_m is the body reference point; attitude is eq. 2.11's body → inertial
// rotation; camera_pitch_rad is θc of eq. 2.9 (−60°: the thesis's 30° from vertical).
// File: name and position_ned_m are required, attitude_deg defaults to [0, 0, 0] and
// camera_pitch_deg to −60.
struct ViewpointSpec {
  std::string name;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  EulerAngles attitude;
  double camera_pitch_rad = DegToRad(-60.0);
};

struct World {
  std::string name;
  GroundSpec ground;
  LightingSpec lighting;
  std::vector<StripSpec> lines;
  std::vector<StripSpec> curbs;
  std::vector<BoxSpec> cars;
  std::vector<BoxSpec> boxes;
  std::vector<RampSpec> ramps;
  std::vector<PatchSpec> low_texture;
  std::vector<ViewpointSpec> viewpoints;
};

// Parses a world; source_name prefixes every message ("lot.yaml: cars[2].size_m: ...").
Expected<World> ParseWorld(const std::string& yaml_text, const std::string& source_name);
Expected<World> ReadWorld(const std::string& path);
// A ground photograph's path (GroundSpec::texture_image) as the world keeps it: a relative one
// taken from base_dir (the world file's folder; empty: the working directory), absolute and
// normalised; an error "<path>: no such image file" when it names no regular file.
Expected<std::string> ResolveGroundImagePath(const std::string& path,
                                             const std::string& base_dir = "");
// The YAML form of a world; ParseWorld(ToYaml(w)) == w up to rounding of degrees.
std::string ToYaml(const World& world);

// Checks ranges and consistency (sizes positive, albedo and level in [0, 1], slopes below
// 60°, objects inside the ground; viewpoints above the ground (D < 0), uniquely and non-empty
// named, |roll|, |pitch| < 90°, camera pitch in [−90°, 90°]); the message names the field.
Status ValidateWorld(const World& world);

// The viewpoint called `name`, or nullptr.
const ViewpointSpec* FindViewpoint(const World& world, const std::string& name);

}  // namespace palace::sim
