// Which sources a tool was built from, for the records it writes: "palace 0.1.0+<git describe>"
// ("-dirty" with uncommitted changes; "palace 0.1.0" alone when built outside git). Made at
// build time by cmake/PalaceBuildInfo.cmake.
#pragma once

namespace palace::tools {

const char* BuildVersion();

// Every tool's --version: when any argument is "--version", prints "<program> (<BuildVersion()>)"
// on stdout and returns true (the tool then exits 0).
bool PrintVersion(int argc, char** argv);

}  // namespace palace::tools
