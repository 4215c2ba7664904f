// Numbers in the simulator's error messages (internal to sim/): shortest "%g" form.
#pragma once

#include <cstdio>
#include <string>

namespace palace::sim::internal {

inline std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

}  // namespace palace::sim::internal
