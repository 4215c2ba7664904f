// Where palace's bundled data is (worlds/*.yaml, data/ of the source tree), found at run time
// so that an installed prefix still works after it is moved: no install path is compiled in.
#pragma once

#include <filesystem>

#include "palace/core/expected.hpp"

namespace palace {

// palace's data folder, the first of:
//   1. $PALACE_DATA_DIR when set and not empty; it must then be a folder (no fallback, so that
//      a mistyped override is an error rather than quietly another data set);
//   2. <folder of the running executable>/../share/palace when it holds worlds/: the installed
//      layout, <prefix>/bin/palace_render beside <prefix>/share/palace/worlds (the relative
//      path follows CMAKE_INSTALL_BINDIR and CMAKE_INSTALL_DATADIR);
//   3. the source tree's data/, only for an executable inside palace's own build tree, so
//      that an installed program never reads a checkout that happens to still be there.
// kNotFound otherwise, naming every place looked at. The executable is /proc/self/exe (Linux).
Expected<std::filesystem::path> DataDir();

}  // namespace palace
