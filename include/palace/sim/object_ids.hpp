// Object ids: which object of a World every rendered pixel sees (ground truth for stereo holes,
// SLAD hazards and the tracker's feature).
//
// Ids are dense and stable for a given World: 0 is the bare ground, then the lists of the world
// file in this order, each in file order: lines, low_texture, curbs, cars, boxes, ramps.
// kNoObject (−1) is the sky: no surface along the ray.
#pragma once

#include <string>

#include "palace/sim/world.hpp"

namespace palace::sim {

enum class ObjectKind { kNone, kGround, kLine, kLowTexture, kCurb, kCar, kBox, kRamp };

inline constexpr int kNoObject = -1;
inline constexpr int kGroundObject = 0;

struct ObjectRef {
  ObjectKind kind = ObjectKind::kNone;
  int index = -1;  // position in the world's list of that kind; −1 for ground and none
};

// The id of the first object of a kind (its list's element 0); ids of a kind are consecutive.
int FirstObjectId(const World& world, ObjectKind kind);
// Number of ids in use: valid ids are 0 .. ObjectCount − 1.
int ObjectCount(const World& world);
// What an id names; kind kNone for kNoObject or an id out of range.
ObjectRef DescribeObject(const World& world, int object_id);
// "ground", "line", "low_texture", "curb", "car", "box", "ramp", "none".
const char* ObjectKindName(ObjectKind kind);
// Raised objects (curbs, cars, boxes, ramps) stand out of the ground; paint and low-texture
// patches are flat decals on it.
bool IsRaised(ObjectKind kind);

}  // namespace palace::sim
