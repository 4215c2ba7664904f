// What palace_log's commands share: their command lines (cli.hpp's conventions, plus options
// that may repeat), the time window, and how damage and undecodable messages are reported.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "palace/bus/event_log.hpp"
#include "palace/core/expected.hpp"

namespace palace::tools::log {

using bus::EventLogReader;
using bus::EventLogWriter;
using bus::LogEvent;
using bus::LogProblem;

// A command's command line, args[0] its name: options and flags as cli.hpp's ParseToolArgs
// takes them (--help answered), exactly `positionals` positional arguments (else exit 2 with
// "give <what>"), and every value of the option `repeatable` in order ("--channel A --channel
// B"; CliArgs keeps only the last).
struct CommandArgs {
  CliArgs args;
  std::vector<std::string> repeated;
  std::optional<int> exit_code;  // set: return it
};
CommandArgs ParseCommandArgs(const std::vector<std::string>& args, const char* usage,
                             const std::set<std::string>& value_options,
                             const std::set<std::string>& flags, std::size_t positionals,
                             const char* what, const std::string& repeatable = "");

// --from S, --to S: seconds since the log's first event, from inclusive, to exclusive.
struct TimeWindow {
  std::int64_t from_us = std::numeric_limits<std::int64_t>::min();
  std::int64_t to_us = std::numeric_limits<std::int64_t>::max();
  bool Contains(std::int64_t since_start_us) const {
    return since_start_us >= from_us && since_start_us < to_us;
  }
};
Expected<TimeWindow> ParseTimeWindow(const CliArgs& args);  // errors: exit 2

// s since the log's first event.
inline double SinceStartS(std::int64_t utime, std::int64_t start_utime) {
  return static_cast<double>(utime - start_utime) * 1e-6;
}

// "palace_log: <message>" on stderr, not failing.
void Warn(const std::string& message);
// The log's damage on stderr, one line a problem (the first 20); true when there was any.
bool ReportDamage(const EventLogReader& reader);

// Undecodable messages of one channel: the first few named on stderr with their event and
// offset, the rest counted.
class UndecodableReport {
 public:
  explicit UndecodableReport(std::string log) : m_log(std::move(log)) {}
  void Add(const LogEvent& event, const std::string& why);
  long count() const { return m_count; }
  void Finish() const;  // "... and N more"

 private:
  std::string m_log, m_channel;
  long m_count = 0;
};

}  // namespace palace::tools::log
