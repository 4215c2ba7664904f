// palace_log compare: two logs' channels, message by message: the check that a replayed
// mission reproduced the recorded one.
#include <deque>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli.hpp"
#include "log_cli.hpp"
#include "log_commands.hpp"
#include "message_types.hpp"

namespace palace::tools::log {
namespace {

using json = nlohmann::json;

constexpr const char* kCompareUsage =
    R"(usage: palace_log compare A B --channel NAME [--channel NAME ...] [--json]

For each channel named: its message count in A and in B, how many are byte-identical pairwise
in order (A's k-th message against B's k-th), and the first that differ: its index, both
messages' utime field and event time (s since each log's first event), and for palace types
the first field whose value differs. Event timestamps are not compared, only messages.

  --channel NAME   a channel to compare (repeat for more)
  --json           {a, b, identical, channels: [{channel, count_a, count_b, identical_pairs,
                   identical, first_difference: null | {index, utime_a, utime_b,
                   log_time_s_a, log_time_s_b, field}}]}
Exit status: 0 every channel has the same count in both logs and every message is
byte-identical; 1 they differ, a channel is in neither log, or a log is missing or damaged;
2 bad command line.
)";

struct Difference {
  long index = 0;
  std::optional<LogEvent> a, b;  // none: that log has no message there
};

struct ChannelCompare {
  long count_a = 0, count_b = 0, identical_pairs = 0, pairs = 0;
  std::deque<LogEvent> pending_a, pending_b;  // not yet paired: one side at most
  std::optional<Difference> first;
};

// Takes one log's next event on a compared channel: paired with the other log's oldest
// unpaired one, or kept until the other log's arrives.
void Take(LogEvent&& e, bool from_a, ChannelCompare* c) {
  ++(from_a ? c->count_a : c->count_b);
  std::deque<LogEvent>& other = from_a ? c->pending_b : c->pending_a;
  if (other.empty()) {
    (from_a ? c->pending_a : c->pending_b).push_back(std::move(e));
    return;
  }
  LogEvent& o = other.front();
  if (e.data == o.data) {
    ++c->identical_pairs;
  } else if (!c->first) {
    c->first = Difference{c->pairs, from_a ? e : o, from_a ? o : e};
  }
  ++c->pairs;
  other.pop_front();
}

// A message's utime field (every palace message but waypoint_t has one), when it decodes.
std::optional<std::string> UtimeField(const LogEvent& e) {
  const auto fingerprint = Fingerprint(e.data);
  const MessageType* type = fingerprint ? FindMessageType(*fingerprint) : nullptr;
  if (type == nullptr) return std::nullopt;
  auto row = type->flatten(e.data.data(), e.data.size(), nullptr, nullptr);
  if (!row) return std::nullopt;
  for (const Cell& cell : *row)
    if (cell.name == "utime") return cell.value;
  return std::nullopt;
}

// The first column whose value differs, for two messages of the same palace type.
std::optional<std::string> FirstDifferentField(const LogEvent& a, const LogEvent& b) {
  const auto fa = Fingerprint(a.data), fb = Fingerprint(b.data);
  if (!fa || fa != fb) return "(the type: fingerprints differ)";
  const MessageType* type = FindMessageType(*fa);
  if (type == nullptr) return std::nullopt;
  auto ra = type->flatten(a.data.data(), a.data.size(), nullptr, nullptr);
  auto rb = type->flatten(b.data.data(), b.data.size(), nullptr, nullptr);
  if (!ra || !rb) return "(a message does not decode)";
  for (std::size_t i = 0; i < ra->size() && i < rb->size(); ++i)
    if ((*ra)[i].name != (*rb)[i].name || (*ra)[i].value != (*rb)[i].value) return (*ra)[i].name;
  if (ra->size() != rb->size())
    return ra->size() > rb->size() ? (*ra)[rb->size()].name : (*rb)[ra->size()].name;
  return std::nullopt;  // equal values, other bytes (a NaN's payload)
}

json DifferenceJson(const Difference& d, std::int64_t start_a, std::int64_t start_b) {
  auto utime = [](const std::optional<LogEvent>& e) {
    const auto u = e ? UtimeField(*e) : std::nullopt;
    return u ? json(std::stoll(*u)) : json();
  };
  auto time = [](const std::optional<LogEvent>& e, std::int64_t start) {
    return e ? json(SinceStartS(e->utime, start)) : json();
  };
  json field;
  if (d.a && d.b) {
    if (const auto f = FirstDifferentField(*d.a, *d.b)) field = *f;
  }
  return {{"index", d.index},
          {"utime_a", utime(d.a)},
          {"utime_b", utime(d.b)},
          {"log_time_s_a", time(d.a, start_a)},
          {"log_time_s_b", time(d.b, start_b)},
          {"field", field}};
}

json ChannelJson(const std::string& name, ChannelCompare& c, std::int64_t start_a,
                 std::int64_t start_b) {
  if (!c.first && c.count_a != c.count_b) {  // all pairs equal: the first unpaired message
    Difference d{c.pairs, std::nullopt, std::nullopt};
    if (!c.pending_a.empty()) d.a = c.pending_a.front();
    if (!c.pending_b.empty()) d.b = c.pending_b.front();
    c.first = std::move(d);
  }
  const bool identical = c.count_a == c.count_b && c.identical_pairs == c.count_a;
  return {{"channel", name},
          {"count_a", c.count_a},
          {"count_b", c.count_b},
          {"identical_pairs", c.identical_pairs},
          {"identical", identical},
          {"first_difference", c.first ? DifferenceJson(*c.first, start_a, start_b) : json()}};
}

std::string ChannelLine(const json& c) {
  const std::string name = c["channel"].get<std::string>();
  const long a = c["count_a"].get<long>(), b = c["count_b"].get<long>();
  if (a == 0 && b == 0) return name + ": in neither log";
  if (c["identical"].get<bool>()) return name + ": identical (" + std::to_string(a) + " messages)";
  std::string line = name + ": differ: " + std::to_string(a) + " messages in A, " +
                     std::to_string(b) + " in B, " +
                     std::to_string(c["identical_pairs"].get<long>()) + " identical pairs";
  const json& d = c["first_difference"];
  line += "; first difference at message " + std::to_string(d["index"].get<long>()) + " (utime ";
  line += (d["utime_a"].is_null() ? "-" : d["utime_a"].dump()) + " in A, " +
          (d["utime_b"].is_null() ? "-" : d["utime_b"].dump()) + " in B)";
  if (d["field"].is_string()) line += ", field " + d["field"].get<std::string>();
  return line;
}

}  // namespace

int RunCompare(const std::vector<std::string>& args) {
  auto ca = ParseCommandArgs(args, kCompareUsage, {"channel"}, {"help", "json"}, 2, "two logs A B",
                             "channel");
  if (ca.exit_code) return *ca.exit_code;
  if (ca.repeated.empty())
    return Fail("compare: give the channels to compare (--channel NAME ...)", kExitUsage);
  const std::string path_a = ca.args.positional()[0], path_b = ca.args.positional()[1];
  PALACE_TOOL_ASSIGN_OR_FAIL(auto reader_a, EventLogReader::Open(path_a), kExitFailure);
  PALACE_TOOL_ASSIGN_OR_FAIL(auto reader_b, EventLogReader::Open(path_b), kExitFailure);
  std::map<std::string, ChannelCompare> channels;
  for (const std::string& name : ca.repeated)
    channels[name];
  // Both logs read in step, one event from each in turn: a replay's messages come in about
  // the same order as the recording's, so few wait unpaired.
  LogEvent e;
  long events_a = 0, events_b = 0;
  std::int64_t start_a = 0, start_b = 0;
  for (bool more_a = true, more_b = true; more_a || more_b;) {
    if (more_a && (more_a = reader_a.Next(&e))) {
      if (events_a++ == 0) start_a = e.utime;
      if (auto it = channels.find(e.channel); it != channels.end())
        Take(std::move(e), true, &it->second);
    }
    if (more_b && (more_b = reader_b.Next(&e))) {
      if (events_b++ == 0) start_b = e.utime;
      if (auto it = channels.find(e.channel); it != channels.end())
        Take(std::move(e), false, &it->second);
    }
  }
  json out = {{"a", path_a}, {"b", path_b}, {"identical", true}, {"channels", json::array()}};
  bool all = true;
  std::set<std::string> done;
  for (const std::string& name : ca.repeated) {  // in the command line's order, once each
    if (!done.insert(name).second) continue;
    ChannelCompare& c = channels[name];
    json j = ChannelJson(name, c, start_a, start_b);
    if (c.count_a == 0 && c.count_b == 0) j["identical"] = false;  // a typo is no success
    all = all && j["identical"].get<bool>();
    out["channels"].push_back(std::move(j));
  }
  const bool damaged_a = ReportDamage(reader_a), damaged_b = ReportDamage(reader_b);
  out["identical"] = all && !damaged_a && !damaged_b;
  if (ca.args.Has("json")) {
    std::cout << out.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  } else {
    for (const json& c : out["channels"])
      std::cout << ChannelLine(c) << "\n";
  }
  std::cout << std::flush;
  return out["identical"].get<bool>() ? kExitOk : kExitFailure;
}

}  // namespace palace::tools::log
