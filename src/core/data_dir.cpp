#include "palace/core/data_dir.hpp"

#include <cstdlib>
#include <string>
#include <system_error>

// Set by src/CMakeLists.txt for this file alone.
#ifndef PALACE_BIN_TO_DATA_DIR
#error "PALACE_BIN_TO_DATA_DIR (the data folder relative to the executables') is not defined"
#endif

namespace palace {
namespace {

namespace fs = std::filesystem;

bool IsDirectory(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

// Whether `path` is `root` or lies below it (both canonical).
bool IsWithin(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

}  // namespace

Expected<fs::path> DataDir() {
  if (const char* env = std::getenv("PALACE_DATA_DIR"); env != nullptr && *env != '\0') {
    if (IsDirectory(env)) return fs::path(env);
    return MakeError(ErrorCode::kNotFound,
                     std::string("PALACE_DATA_DIR is '") + env + "', which is not a folder");
  }
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) {
    return MakeError(ErrorCode::kNotFound,
                     "palace's data folder: PALACE_DATA_DIR is not set and the running "
                     "executable is unknown (/proc/self/exe: " +
                         ec.message() + ")");
  }
  const fs::path installed = (exe.parent_path() / PALACE_BIN_TO_DATA_DIR).lexically_normal();
  if (IsDirectory(installed / "worlds")) return installed;
  std::string looked = "PALACE_DATA_DIR is not set, " + installed.string() + " has no worlds/";
#if defined(PALACE_BUILD_TREE_DIR) && defined(PALACE_SOURCE_DATA_DIR)
  const fs::path build_tree = fs::weakly_canonical(PALACE_BUILD_TREE_DIR, ec);
  if (!ec && IsWithin(exe, build_tree)) {
    if (IsDirectory(PALACE_SOURCE_DATA_DIR)) return fs::path(PALACE_SOURCE_DATA_DIR);
    looked += ", and the source tree's " PALACE_SOURCE_DATA_DIR " is not a folder";
  }
#endif
  return MakeError(ErrorCode::kNotFound, "palace's data folder not found for " + exe.string() +
                                             ": " + looked + " (set PALACE_DATA_DIR)");
}

}  // namespace palace
