// Triangles of a World (internal to sim/): one vertex stream, no indices.
#pragma once

#include <vector>

#include "palace/sim/world.hpp"

namespace palace::sim::internal {

enum class Material : int { kAsphalt = 0, kFlat = 1, kPaint = 2, kObject = 3 };

struct Vertex {
  float position[3];  // inertial NED, metres
  float normal[3];
  float albedo;
  float material;   // Material as a float, for the vertex stream
  float object_id;  // object_ids.hpp numbering, exact in float below 2^24
};

// Ground (a grid of quads at D = 0), paint and low-texture patches a few millimetres above
// it, curbs and boxes as boxes, cars as a body with a glazed cabin inside their box, ramps as
// wedges. Every 3 vertices are one triangle; triangle i is gl_PrimitiveID i when drawn, and
// the ray caster's triangle i.
std::vector<Vertex> BuildSceneMesh(const World& world);

}  // namespace palace::sim::internal
