#include "palace/sim/object_ids.hpp"

#include <array>
#include <cstddef>

namespace palace::sim {
namespace {

// The kinds that carry lists, in id order, with their list sizes.
std::array<std::pair<ObjectKind, int>, 6> Lists(const World& w) {
  auto n = [](const auto& v) { return static_cast<int>(v.size()); };
  return {{{ObjectKind::kLine, n(w.lines)},
           {ObjectKind::kLowTexture, n(w.low_texture)},
           {ObjectKind::kCurb, n(w.curbs)},
           {ObjectKind::kCar, n(w.cars)},
           {ObjectKind::kBox, n(w.boxes)},
           {ObjectKind::kRamp, n(w.ramps)}}};
}

}  // namespace

int FirstObjectId(const World& world, ObjectKind kind) {
  if (kind == ObjectKind::kGround) return kGroundObject;
  int id = kGroundObject + 1;
  for (const auto& [k, count] : Lists(world)) {
    if (k == kind) return id;
    id += count;
  }
  return kNoObject;
}

int ObjectCount(const World& world) {
  int count = 1;
  for (const auto& list : Lists(world))
    count += list.second;
  return count;
}

ObjectRef DescribeObject(const World& world, int object_id) {
  if (object_id == kGroundObject) return {ObjectKind::kGround, -1};
  int id = kGroundObject + 1;
  for (const auto& [kind, count] : Lists(world)) {
    if (object_id >= id && object_id < id + count) return {kind, object_id - id};
    id += count;
  }
  return {};
}

const char* ObjectKindName(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kGround:
      return "ground";
    case ObjectKind::kLine:
      return "line";
    case ObjectKind::kLowTexture:
      return "low_texture";
    case ObjectKind::kCurb:
      return "curb";
    case ObjectKind::kCar:
      return "car";
    case ObjectKind::kBox:
      return "box";
    case ObjectKind::kRamp:
      return "ramp";
    case ObjectKind::kNone:
      break;
  }
  return "none";
}

bool IsRaised(ObjectKind kind) {
  return kind == ObjectKind::kCurb || kind == ObjectKind::kCar || kind == ObjectKind::kBox ||
         kind == ObjectKind::kRamp;
}

}  // namespace palace::sim
