// The command-line layer every palace tool shares (with cli_args.hpp's parser): one way to
// start (the tool's name, --version), one way to fail (a message naming the tool, exit 1 on bad
// input or a failure, 2 on a bad command line), and checked output files.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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

// "tool COMMAND [arguments]": each command's function gets the arguments from the command's name
// on (args[0] is the name).
struct Subcommand {
  const char* name;
  int (*run)(const std::vector<std::string>& args);
};
// Runs the command argv[1] names. No command: `usage` on stderr, exit 2; --help, -h or help:
// `usage` on stdout, exit 0; a name not in `commands`: refused, exit 2.
int RunSubcommand(int argc, char** argv, const char* usage,
                  std::initializer_list<Subcommand> commands);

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

// In a tool's int-returning function: `lhs` (a declaration such as `auto board`, or something
// to assign to) gets the value of the Expected<T> `expr`; on an error, Fail with its message and
// `code`. Several statements, so a statement of a block of its own (not the body of an
// unbraced if or for).
#define PALACE_TOOL_ASSIGN_OR_FAIL(lhs, expr, code)                                           \
  PALACE_TOOL_ASSIGN_OR_FAIL_IMPL_(PALACE_TOOL_CONCAT_(palace_tool_expected_, __LINE__), lhs, \
                                   expr, ::palace::tools::Fail(palace_tool_error_, (code)))
// The same with the message prefixed: "<context>: <message>".
#define PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(lhs, expr, code, context)   \
  PALACE_TOOL_ASSIGN_OR_FAIL_IMPL_(                                    \
      PALACE_TOOL_CONCAT_(palace_tool_expected_, __LINE__), lhs, expr, \
      ::palace::tools::Fail(palace_tool_error_.WithContext(context), (code)))

// The macros' parts: a temporary named after the line, so that several can share a scope.
#define PALACE_TOOL_CONCAT_INNER_(a, b) a##b
#define PALACE_TOOL_CONCAT_(a, b) PALACE_TOOL_CONCAT_INNER_(a, b)
#define PALACE_TOOL_ASSIGN_OR_FAIL_IMPL_(temp, lhs, expr, fail) \
  auto temp = (expr);                                           \
  if (!temp) {                                                  \
    const ::palace::Error& palace_tool_error_ = temp.error();   \
    return fail;                                                \
  }                                                             \
  lhs = std::move(*temp)
