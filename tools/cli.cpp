#include "cli.hpp"

#include <cstdio>
#include <fstream>

#include "build_info.hpp"

namespace palace::tools {
namespace {

struct ToolIdentity {
  std::string name = "palace";
  bool usage_hint = false;
};

ToolIdentity& Identity() {
  static ToolIdentity identity;
  return identity;
}

}  // namespace

int RunTool(const char* name, int argc, char** argv, int (*body)(int, char**), bool usage_hint) {
  Identity() = {name, usage_hint};
  if (PrintVersion(argc, argv)) return kExitOk;
  return body(argc, argv);
}

int Fail(const std::string& message, int code) {
  const ToolIdentity& id = Identity();
  std::fprintf(stderr, "%s: %s\n", id.name.c_str(), message.c_str());
  if (code == kExitUsage && id.usage_hint)
    std::fprintf(stderr, "try '%s --help'\n", id.name.c_str());
  std::fflush(stderr);
  return code;
}

ToolArgs ParseToolArgs(int argc, char** argv, const char* usage,
                       const std::set<std::string>& value_options,
                       const std::set<std::string>& flags, bool allow_positional) {
  ToolArgs out;
  auto parsed = CliArgs::Parse(argc, argv, value_options, flags);
  if (!parsed) {
    out.exit_code = Fail(parsed.error(), kExitUsage);
    return out;
  }
  out.args = std::move(*parsed);
  if (out.args.Has("help")) {
    std::fputs(usage, stdout);
    out.exit_code = kExitOk;
  } else if (!allow_positional && !out.args.positional().empty()) {
    out.exit_code = Fail("unexpected argument '" + out.args.positional()[0] + "'", kExitUsage);
  }
  return out;
}

int RunSubcommand(int argc, char** argv, const char* usage,
                  std::initializer_list<Subcommand> commands) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fflush(stdout);
    std::fputs(usage, stderr);
    return kExitUsage;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(usage, stdout);
    return kExitOk;
  }
  for (const Subcommand& command : commands)
    if (args[0] == command.name) return command.run(args);
  return Fail("unknown command '" + args[0] + "' (see --help)", kExitUsage);
}

Status WriteTextFile(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return MakeError(ErrorCode::kIoError, path.string() + ": cannot write");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) return MakeError(ErrorCode::kIoError, path.string() + ": cannot write");
  return Status::Ok();
}

Status WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& json) {
  return WriteTextFile(path, json.dump(2) + "\n");
}

}  // namespace palace::tools
