// palace_log: the flight-log tool. LCM event logs (lcm-logger, lcm::LogFile, file:// LCM)
// listed, exported as CSV and PNG, cut and compared, every byte read as untrusted (docs/logs.md).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli.hpp"
#include "log/log_cli.hpp"
#include "log/log_commands.hpp"
#include "log/message_types.hpp"

namespace {

using json = nlohmann::json;
using palace::tools::Fail;
using palace::tools::kExitFailure;
using palace::tools::kExitOk;
using palace::tools::kExitUsage;
namespace plog = palace::tools::log;

constexpr const char* kUsage = R"(usage: palace_log COMMAND ARGUMENTS [options]

Flight logs: the LCM event logs that lcm-logger, lcm::LogFile and file:// LCM URLs write
(docs/logs.md). Every byte of a log is untrusted: damage is reported with its offset and
skipped, messages that do not decode as their type are counted, and what could be read is
still reported.

  info LOG                 per channel: type, count, first/last time, rate, bytes, undecodable
  csv LOG --channel NAME   one channel's messages as CSV, one row each
  images LOG -o DIR        stereo pairs (stereo_image_pair_t) as PNG files, with images.csv
  cut LOG -o OUT           a time range and/or some channels as a new log
  compare A B --channel NAME
                           channels of two logs, message by message (byte-identical?)
  types                    the palace message types known, with fingerprints and fields

Times are seconds since the log's first event (event timestamps, as recorded).
'palace_log COMMAND --help' describes one command.
Exit status: 0 done, 1 bad input (a missing or damaged log, undecodable messages, logs that
differ) or a failure, 2 bad command line.
)";

constexpr const char* kInfoUsage = R"(usage: palace_log info LOG [--json]

Per channel: the message type (palace types known by their LCM fingerprint; others
"unknown"), count, first and last time (s since the log's first event), mean rate
((count - 1) / (last - first), 0 below two messages), bytes of messages, and how many did not
decode as the type (cut short, impossible lengths, bytes left over, another fingerprint than
the channel's first). Damage to the log itself (bytes that are not events, an event cut
short) is reported on stderr with its offset, and what could be read is still listed.

  --json         {file, duration_s, events, bytes, channels: [{channel, type, fingerprint,
                 count, rate_hz, first_s, last_s, bytes, undecodable}], problems: [{offset,
                 message}]}
Exit status: 0 listed (undecodable messages are counted, not failed), 1 the log is missing or
damaged (still listed), 2 bad command line.
)";

constexpr const char* kTypesUsage = R"(usage: palace_log types [--json]

The palace message types palace_log decodes (lcmtypes/palace/*.lcm): name, LCM fingerprint
and fields in the .lcm's order.
  --json         {types: [{type, fingerprint, fields: [...]}]}
)";

constexpr const char* kCutUsage =
    R"(usage: palace_log cut LOG -o OUT [--from S] [--to S] [--channel NAME ...|--channels REGEX]

Write a new LCM log with LOG's events from --from (inclusive) to --to (exclusive), in s since
LOG's first event, optionally only some channels. Events keep their recorded timestamps and
bytes; they are numbered from 0 again (as lcm-logger numbers them). OUT may not be LOG.

  -o, --output OUT     the new log (overwritten)
  --from S, --to S     the time range (default: all)
  --channel NAME       keep this channel (repeat for more); a name not in LOG is an error
  --channels REGEX     keep the channels whose whole name matches (ECMAScript regex)
  -q, --quiet          no summary on stderr
Exit status: 0 written, 1 LOG missing or damaged (what could be read is still written) or a
--channel not in it, 2 bad command line.
)";

struct ChannelInfo {
  std::optional<std::int64_t> fingerprint;  // of its first message
  const plog::MessageType* type = nullptr;
  long count = 0, undecodable = 0;
  std::uint64_t bytes = 0;
  std::int64_t first_utime = 0, last_utime = 0;
};

// Whether a message decodes as its channel's type; the reason when it does not.
std::string UndecodableReason(const ChannelInfo& c, const plog::LogEvent& e) {
  const auto fingerprint = plog::Fingerprint(e.data);
  if (!fingerprint) return "shorter than a fingerprint (" + std::to_string(e.data.size()) + " B)";
  if (*fingerprint != *c.fingerprint)
    return "fingerprint " + plog::FingerprintHex(*fingerprint) + ", not the channel's " +
           plog::FingerprintHex(*c.fingerprint);
  if (c.type == nullptr) return "";  // not a palace type: not decoded
  auto row = c.type->flatten(e.data.data(), e.data.size(), nullptr, nullptr);
  return row ? "" : std::string("not a ") + c.type->name + ": " + row.error().message;
}

json InfoJson(const std::string& path, const plog::EventLogReader& reader,
              const std::map<std::string, ChannelInfo>& channels, long events, std::int64_t start,
              std::int64_t end) {
  json j = {{"file", path},
            {"duration_s", plog::SinceStartS(end, start)},
            {"events", events},
            {"bytes", reader.size_bytes()},
            {"channels", json::array()},
            {"problems", json::array()}};
  for (const auto& [name, c] : channels) {
    const double span_s = plog::SinceStartS(c.last_utime, c.first_utime);
    j["channels"].push_back(
        {{"channel", name},
         {"type", c.type ? c.type->name : "unknown"},
         {"fingerprint", c.fingerprint ? json(plog::FingerprintHex(*c.fingerprint)) : json()},
         {"count", c.count},
         {"rate_hz", c.count >= 2 && span_s > 0 ? static_cast<double>(c.count - 1) / span_s : 0.0},
         {"first_s", plog::SinceStartS(c.first_utime, start)},
         {"last_s", plog::SinceStartS(c.last_utime, start)},
         {"bytes", c.bytes},
         {"undecodable", c.undecodable}});
  }
  for (const plog::LogProblem& p : reader.problems())
    j["problems"].push_back({{"offset", p.offset}, {"message", p.message}});
  return j;
}

void PrintInfoTable(const json& j) {
  std::printf("%s: %ld events, %.3f s, %zu channels\n", j["file"].get<std::string>().c_str(),
              j["events"].get<long>(), j["duration_s"].get<double>(), j["channels"].size());
  std::printf("%-28s %-26s %8s %9s %10s %10s %12s %11s\n", "channel", "type", "count", "rate_Hz",
              "first_s", "last_s", "bytes", "undecodable");
  for (const json& c : j["channels"]) {
    std::string type = c["type"].get<std::string>();
    if (type == "unknown" && c["fingerprint"].is_string())
      type += " " + c["fingerprint"].get<std::string>();
    std::printf("%-28s %-26s %8ld %9.3f %10.3f %10.3f %12llu %11ld\n",
                c["channel"].get<std::string>().c_str(), type.c_str(), c["count"].get<long>(),
                c["rate_hz"].get<double>(), c["first_s"].get<double>(), c["last_s"].get<double>(),
                c["bytes"].get<unsigned long long>(), c["undecodable"].get<long>());
  }
}

}  // namespace

namespace palace::tools::log {

int RunInfo(const std::vector<std::string>& args) {
  auto ca = ParseCommandArgs(args, kInfoUsage, {}, {"help", "json"}, 1, "one LOG");
  if (ca.exit_code) return *ca.exit_code;
  const std::string path = ca.args.positional()[0];
  PALACE_TOOL_ASSIGN_OR_FAIL(auto reader, EventLogReader::Open(path), kExitFailure);
  std::map<std::string, ChannelInfo> channels;
  std::map<std::string, UndecodableReport> reports;
  LogEvent e;
  long events = 0;
  std::int64_t start = 0, end = 0;
  while (reader.Next(&e)) {
    if (events++ == 0) start = end = e.utime;
    end = std::max(end, e.utime);
    ChannelInfo& c = channels[e.channel];
    if (c.count++ == 0) c.first_utime = e.utime;
    if (!c.fingerprint) {  // the channel's type: its first message's with a fingerprint
      c.fingerprint = Fingerprint(e.data);
      if (c.fingerprint) c.type = FindMessageType(*c.fingerprint);
    }
    c.last_utime = e.utime;
    c.bytes += e.data.size();
    if (const std::string why = UndecodableReason(c, e); !why.empty()) {
      ++c.undecodable;
      reports.try_emplace(e.channel, path).first->second.Add(e, why);
    }
  }
  for (const auto& [name, report] : reports)
    report.Finish();
  const json j = InfoJson(path, reader, channels, events, start, end);
  if (ca.args.Has("json")) {
    std::cout << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  } else {
    PrintInfoTable(j);
  }
  std::cout << std::flush;
  return ReportDamage(reader) ? kExitFailure : kExitOk;
}

int RunTypes(const std::vector<std::string>& args) {
  auto ca = ParseCommandArgs(args, kTypesUsage, {}, {"help", "json"}, 0, "no arguments");
  if (ca.exit_code) return *ca.exit_code;
  json types = json::array();
  for (const MessageType& t : MessageTypes())
    types.push_back(
        {{"type", t.name}, {"fingerprint", FingerprintHex(t.fingerprint)}, {"fields", t.fields}});
  if (ca.args.Has("json")) {
    std::cout << json{{"types", types}}.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
    return kExitOk;
  }
  for (const json& t : types) {
    std::string fields;
    for (const auto& f : t["fields"])
      fields += (fields.empty() ? "" : " ") + f.get<std::string>();
    std::printf("%-22s %s  %s\n", t["type"].get<std::string>().c_str(),
                t["fingerprint"].get<std::string>().c_str(), fields.c_str());
  }
  return kExitOk;
}

namespace {

// Which channels cut keeps: all, those named, or those a regex matches whole.
struct ChannelFilter {
  std::set<std::string> names;
  std::optional<std::regex> pattern;
  bool Keeps(const std::string& channel) const {
    if (pattern) return std::regex_match(channel, *pattern);
    return names.empty() || names.count(channel) > 0;
  }
};

Expected<ChannelFilter> ParseChannelFilter(const CommandArgs& ca) {
  ChannelFilter filter;
  filter.names.insert(ca.repeated.begin(), ca.repeated.end());
  if (ca.args.Has("channels")) {
    if (!filter.names.empty())
      return MakeError(ErrorCode::kInvalidArgument, "give --channel or --channels, not both");
    try {
      filter.pattern = std::regex(ca.args.Get("channels"), std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      return MakeError(ErrorCode::kInvalidArgument, "--channels: '" + ca.args.Get("channels") +
                                                        "' is not a regex (" + e.what() + ")");
    }
  }
  return filter;
}

}  // namespace

int RunCut(const std::vector<std::string>& args) {
  const std::set<std::string> options = {"output", "from", "to", "channel", "channels"};
  auto ca = ParseCommandArgs(args, kCutUsage, options, {"help", "quiet"}, 1, "one LOG", "channel");
  if (ca.exit_code) return *ca.exit_code;
  const std::string path = ca.args.positional()[0], out_path = ca.args.Get("output");
  if (out_path.empty()) return Fail("cut: give the new log (-o OUT)", kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(const TimeWindow window, ParseTimeWindow(ca.args), kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(const ChannelFilter filter, ParseChannelFilter(ca), kExitUsage);
  std::error_code ec;
  if (std::filesystem::equivalent(path, out_path, ec))
    return Fail("cut: -o " + out_path + " is the log being cut", kExitUsage);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto reader, EventLogReader::Open(path), kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto writer, EventLogWriter::Create(out_path), kExitFailure);
  LogEvent e;
  long events = 0, kept = 0;
  std::int64_t start = 0;
  std::set<std::string> seen;
  while (reader.Next(&e)) {
    if (events++ == 0) start = e.utime;
    seen.insert(e.channel);
    if (!window.Contains(e.utime - start) || !filter.Keeps(e.channel)) continue;
    PALACE_TOOL_CHECK(writer.Write(e), kExitFailure);
    ++kept;
  }
  PALACE_TOOL_CHECK(writer.Close(), kExitFailure);
  bool failed = ReportDamage(reader);
  for (const std::string& name : filter.names)
    if (!seen.count(name)) {
      Warn("cut: " + path + " has no channel " + name);
      failed = true;
    }
  if (!ca.args.Has("quiet"))
    Warn("cut: kept " + std::to_string(kept) + " of " + std::to_string(events) + " events in " +
         out_path);
  return failed ? kExitFailure : kExitOk;
}

}  // namespace palace::tools::log

namespace {

int Main(int argc, char** argv) {
  // A log's bytes are checked before anything trusts them; this is the net under what those
  // checks did not foresee (an allocation that fails), so that it is a message, not a crash.
  try {
    return palace::tools::RunSubcommand(argc, argv, kUsage,
                                        {{"info", plog::RunInfo},
                                         {"csv", plog::RunCsv},
                                         {"images", plog::RunImages},
                                         {"cut", plog::RunCut},
                                         {"compare", plog::RunCompare},
                                         {"types", plog::RunTypes}});
  } catch (const std::exception& e) {
    return Fail(std::string("unexpected failure: ") + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_log", argc, argv, Main, true);
}
