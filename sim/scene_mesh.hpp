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
  float material;  // Material as a float, for the vertex stream
};

// Ground (a grid of quads at D = 0), paint and low-texture patches a few millimetres above
// it, curbs, cars and boxes as boxes, ramps as wedges.
std::vector<Vertex> BuildSceneMesh(const World& world);

}  // namespace palace::sim::internal
