// Command-line values the simulator's tools share (palace_sim, palace_mission): a turbulence
// level by name and the built-in stereo rig at a WxH size. Errors name the option.
#pragma once

#include <sstream>
#include <string>

#include "palace/core/expected.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/wind.hpp"

namespace palace::tools {

// "none", "light", "moderate" or "severe" (--turbulence).
inline Expected<sim::TurbulenceLevel> ParseTurbulence(const std::string& name) {
  for (auto level : {sim::TurbulenceLevel::kNone, sim::TurbulenceLevel::kLight,
                     sim::TurbulenceLevel::kModerate, sim::TurbulenceLevel::kSevere})
    if (name == sim::TurbulenceLevelName(level)) return level;
  return MakeError(ErrorCode::kInvalidArgument,
                   "--turbulence: '" + name + "' is not none, light, moderate or severe");
}

// "WxH" (--image-size): the built-in rig at that 4:3 size.
inline Expected<sim::StereoRig> ParseImageSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof())
    return MakeError(ErrorCode::kInvalidArgument, "--image-size: '" + text + "' is not WxH");
  auto rig = sim::DefaultStereoRigOfSize(w, h);
  if (!rig) return rig.error().WithContext("--image-size");
  return rig;
}

}  // namespace palace::tools
