#include <cstdio>
#include <cstring>
#include <string>

#include "build_info.hpp"

namespace palace::tools {

bool PrintVersion(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--version") != 0) continue;
    // The program's own name (its last path component), then the sources it was built from.
    const std::string path = argv[0] != nullptr ? argv[0] : "palace";
    const auto slash = path.find_last_of('/');
    std::printf("%s (%s)\n", path.substr(slash == std::string::npos ? 0 : slash + 1).c_str(),
                BuildVersion());
    return true;
  }
  return false;
}

}  // namespace palace::tools
