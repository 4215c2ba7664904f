// Which sources a tool was built from, for the records it writes: "palace 0.1.0+<git describe>"
// ("-dirty" with uncommitted changes; "palace 0.1.0" alone when built outside git). Made at
// build time by cmake/PalaceBuildInfo.cmake.
#pragma once

namespace palace::tools {

const char* BuildVersion();

}  // namespace palace::tools
