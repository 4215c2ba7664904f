// The command-line layer every palace tool shares (with cli_args.hpp's parser): one way to
// start (the tool's name, --version), one way to fail (a message naming the tool, exit 1 on bad
// input or a failure, 2 on a bad command line), and checked output files.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "cli_args.hpp"
#include "palace/core/expected.hpp"

namespace palace::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // bad input, or the work failed
inline constexpr int kExitUsage = 2;    // a bad command line

// Runs a tool's body: the name every message starts with, then --version (answered before any
// other argument is looked at), then body(argc, argv)'s exit code. usage_hint: a bad command
// line also prints "try '<name> --help'".
int RunTool(const char* name, int argc, char** argv, int (*body)(int, char**),
            bool usage_hint = false);

// "<tool>: <message>" on stderr; returns code.
int Fail(const std::string& message, int code = kExitFailure);
inline int Fail(const Error& error, int code = kExitFailure) {
  return Fail(error.message, code);
}

// The start every tool's Run shares: the command line parsed (cli_args.hpp), --help answered
// with `usage` on stdout (exit 0), positional arguments refused unless allowed (exit 2).
struct ToolArgs {
  CliArgs args;
  std::optional<int> exit_code;  // set: return it
};
ToolArgs ParseToolArgs(int argc, char** argv, const char* usage,
                       const std::set<std::string>& value_options,
                       const std::set<std::string>& flags, bool allow_positional = false);

// Checked writes: an error names the file (a full disk or a missing folder is not silent).
Status WriteTextFile(const std::filesystem::path& path, std::string_view text);
Status WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& json);

}  // namespace palace::tools

// In a tool's int-returning function: on an error, Fail with its message and `code`.
#define PALACE_TOOL_CHECK(expr, code)                                              \
  do {                                                                             \
    if (const ::palace::Status palace_tool_status_ = (expr); !palace_tool_status_) \
      return ::palace::tools::Fail(palace_tool_status_.error(), (code));           \
  } while (false)
