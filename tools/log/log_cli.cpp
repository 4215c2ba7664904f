#include "log_cli.hpp"

#include <cmath>
#include <cstdio>

#include "cli.hpp"

namespace palace::tools::log {
namespace {

constexpr std::size_t kProblemsShown = 20;
constexpr long kUndecodableShown = 5;

// The values of `name` in a command line that CliArgs has accepted, read the way it reads them.
std::vector<std::string> RepeatedValues(const std::vector<std::string>& args,
                                        const std::set<std::string>& value_options,
                                        const std::string& name) {
  std::vector<std::string> values;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string a = args[i] == "-o" ? "--output" : args[i];
    if (a.rfind("--", 0) != 0) continue;
    const auto eq = a.find('=');
    const std::string key = a.substr(2, eq == std::string::npos ? eq : eq - 2);
    if (!value_options.count(key)) continue;
    std::string value;
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    }
    if (key == name) values.push_back(value);
  }
  return values;
}

}  // namespace

CommandArgs ParseCommandArgs(const std::vector<std::string>& args, const char* usage,
                             const std::set<std::string>& value_options,
                             const std::set<std::string>& flags, std::size_t positionals,
                             const char* what, const std::string& repeatable) {
  std::vector<std::string> storage = args;
  std::vector<char*> argv;
  for (std::string& a : storage)
    argv.push_back(a.data());
  ToolArgs parsed =
      ParseToolArgs(static_cast<int>(argv.size()), argv.data(), usage, value_options, flags, true);
  CommandArgs out;
  out.exit_code = parsed.exit_code;
  out.args = std::move(parsed.args);
  if (out.exit_code) return out;
  const auto& given = out.args.positional();
  if (given.size() != positionals) {
    const std::string extra = given.size() > positionals ? ", not '" + given.back() + "'" : "";
    out.exit_code = Fail(args[0] + ": give " + what + extra + " (see --help)", kExitUsage);
    return out;
  }
  if (!repeatable.empty()) out.repeated = RepeatedValues(args, value_options, repeatable);
  return out;
}

Expected<TimeWindow> ParseTimeWindow(const CliArgs& args) {
  constexpr double kMaxS = 1e10;  // 300 years: beyond any flight, within int64 µs
  auto from = args.Number("from", -kMaxS, -kMaxS, kMaxS);
  auto to = args.Number("to", kMaxS, -kMaxS, kMaxS);
  if (!from) return from.error();
  if (!to) return to.error();
  if (*to <= *from)
    return MakeError(ErrorCode::kInvalidArgument, "--to must be after --from, got --from " +
                                                      args.Get("from", "(none)") + " --to " +
                                                      args.Get("to", "(none)"));
  TimeWindow w;
  if (args.Has("from")) w.from_us = std::llround(*from * 1e6);
  if (args.Has("to")) w.to_us = std::llround(*to * 1e6);
  return w;
}

void Warn(const std::string& message) {
  std::fflush(stdout);
  std::fprintf(stderr, "palace_log: %s\n", message.c_str());
}

bool ReportDamage(const EventLogReader& reader) {
  const auto& problems = reader.problems();
  for (std::size_t i = 0; i < problems.size() && i < kProblemsShown; ++i)
    Warn(reader.path() + ": offset " + std::to_string(problems[i].offset) + ": " +
         problems[i].message);
  if (problems.size() > kProblemsShown)
    Warn(reader.path() + ": and " + std::to_string(problems.size() - kProblemsShown) +
         " more problems");
  return !problems.empty();
}

void UndecodableReport::Add(const LogEvent& event, const std::string& why) {
  if (++m_count <= kUndecodableShown)
    Warn(m_log + ": " + event.channel + " event " + std::to_string(event.eventnum) + " (offset " +
         std::to_string(event.offset) + "): " + why);
  m_channel = event.channel;
}

void UndecodableReport::Finish() const {
  if (m_count > kUndecodableShown)
    Warn(m_log + ": and " + std::to_string(m_count - kUndecodableShown) +
         " more undecodable messages on " + m_channel);
}

}  // namespace palace::tools::log
