// The bundled world files the simulator tests read (data/worlds of the source tree).
#pragma once

#include <string>

namespace palace::test {

inline const std::string kWorldsDir = std::string(PALACE_SOURCE_DIR) + "/data/worlds";

}  // namespace palace::test
