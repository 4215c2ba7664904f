#include "palace/mission/mission_replay.hpp"

#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <optional>

#include "palace/bus/event_log.hpp"
#include "palace/bus/lockstep.hpp"
#include "palace/bus/log_recorder.hpp"
#include "palace/mission/mission_node.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/sim_step_t.hpp"
#include "palace/slad_result_t.hpp"

namespace palace::mission {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Re-encodes a message with its wall-clock fields cleared (the header's list), or returns it as
// it is when it is not one of those types or does not decode.
template <typename T, typename Clear>
Bytes Cleared(const Bytes& bytes, Clear clear) {
  T m;
  if (!msgs::DecodeMessage(bytes.data(), bytes.size(), &m)) return bytes;
  clear(&m);
  Bytes out(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(out.data(), 0, static_cast<int>(out.size())) < 0) return bytes;
  return out;
}

Bytes WithoutWallClock(const std::string& channel, const Bytes& bytes) {
  if (channel == "PALACE_SLAD_RESULT")
    return Cleared<palace::slad_result_t>(bytes,
                                          [](palace::slad_result_t* m) { m->processing_s = 0; });
  if (channel == "PALACE_MISSION_STATUS")
    return Cleared<palace::mission_status_t>(bytes, [](palace::mission_status_t* m) {
      m->text = m->text.substr(0, m->text.find(" | cycle"));
    });
  return bytes;
}

// Every palace message starts with its 8-byte fingerprint and then utime (big-endian).
std::optional<std::int64_t> UtimeOf(const Bytes& bytes) {
  if (bytes.size() < 16) return std::nullopt;
  std::uint64_t v = 0;
  for (int i = 8; i < 16; ++i)
    v = (v << 8) | bytes[static_cast<std::size_t>(i)];
  return static_cast<std::int64_t>(v);
}

// The seq that follows utime in every palace message.
std::optional<std::int64_t> SeqOf(const std::uint8_t* data, std::size_t size) {
  if (size < 24) return std::nullopt;
  std::uint64_t v = 0;
  for (std::size_t i = 16; i < 24; ++i)
    v = (v << 8) | data[i];
  return static_cast<std::int64_t>(v);
}

// Missing messages per channel, from the gaps in their seq (a step's waiting seq −1 aside).
class SeqGaps {
 public:
  void Add(const std::string& channel, const std::uint8_t* data, std::size_t size) {
    const auto seq = SeqOf(data, size);
    if (!seq || *seq < 0) return;
    auto [it, first] = m_last.try_emplace(channel, *seq);
    if (!first && *seq > it->second + 1) m_gaps[channel] += *seq - it->second - 1;
    if (!first) it->second = std::max(it->second, *seq);
  }
  const std::map<std::string, std::int64_t>& gaps() const { return m_gaps; }

 private:
  std::map<std::string, std::int64_t> m_last, m_gaps;
};

std::string Describe(const Bytes& recorded, const Bytes& replayed) {
  const auto a = UtimeOf(recorded), b = UtimeOf(replayed);
  std::string s = "recorded " + std::to_string(recorded.size()) + " bytes";
  if (a) s += " (utime " + std::to_string(*a) + ")";
  s += ", replayed " + std::to_string(replayed.size()) + " bytes";
  if (b) s += " (utime " + std::to_string(*b) + ")";
  return s;
}

ReplayChannel Compare(const std::string& channel, const std::vector<Bytes>& recorded,
                      const std::vector<Bytes>& replayed) {
  ReplayChannel c;
  c.channel = channel;
  c.recorded = static_cast<std::int64_t>(recorded.size());
  c.replayed = static_cast<std::int64_t>(replayed.size());
  const std::size_t n = std::min(recorded.size(), replayed.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (WithoutWallClock(channel, recorded[i]) == WithoutWallClock(channel, replayed[i])) {
      ++c.identical;
    } else if (c.first_difference < 0) {
      c.first_difference = static_cast<std::int64_t>(i);
      c.difference =
          "message " + std::to_string(i) + " differs: " + Describe(recorded[i], replayed[i]);
    }
  }
  if (c.first_difference < 0 && recorded.size() != replayed.size()) {
    c.first_difference = static_cast<std::int64_t>(n);
    c.difference = std::to_string(c.recorded) + " recorded, " + std::to_string(c.replayed) +
                   " replayed: the first " + std::to_string(n) + " are the same";
  }
  return c;
}

// The outputs the replayed node publishes, per channel, in order.
class OutputCapture {
 public:
  explicit OutputCapture(lcm::LCM* lcm) : m_lcm(lcm) {
    for (const char* channel : kMissionOutputChannels)
      m_subscriptions.push_back(lcm->subscribe(channel, &OutputCapture::OnMessage, this));
  }
  ~OutputCapture() {
    for (lcm::Subscription* s : m_subscriptions)
      m_lcm->unsubscribe(s);
  }
  OutputCapture(const OutputCapture&) = delete;
  OutputCapture& operator=(const OutputCapture&) = delete;
  std::map<std::string, std::vector<Bytes>>& messages() { return m_messages; }

 private:
  void OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
    m_messages[channel].emplace_back(p, p + rbuf->data_size);
  }
  lcm::LCM* m_lcm;
  std::vector<lcm::Subscription*> m_subscriptions;
  std::map<std::string, std::vector<Bytes>> m_messages;
};

bool IsInput(const std::string& channel) {
  if (channel == bus::kSimStepChannel) return true;
  for (const char* c : kMissionInputChannels)
    if (channel == c) return true;
  return false;
}

bool IsOutput(const std::string& channel) {
  for (const char* c : kMissionOutputChannels)
    if (channel == c) return true;
  return false;
}

// The log opened with palace's own reader (bus/event_log.hpp): LCM's stops without a word at
// damage and drops the last good event before it.
Expected<bus::EventLogReader> OpenLog(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return MakeError(ErrorCode::kNotFound, path + ": no such log file");
  return bus::EventLogReader::Open(path);
}

// The damage the reader skipped, as one sentence (empty: none).
std::string LogProblem(const bus::EventLogReader& log, std::int64_t events) {
  if (log.problems().empty()) return "";
  std::string where;
  for (const bus::LogProblem& p : log.problems())
    where +=
        (where.empty() ? "" : "; ") + ("offset " + std::to_string(p.offset) + ": ") + p.message;
  return log.path() + ": the log is cut short or corrupt (" + where + "); the " +
         std::to_string(events) + " events read were replayed";
}

void CompareChannels(const std::map<std::string, std::vector<Bytes>>& recorded,
                     const std::map<std::string, std::vector<Bytes>>& replayed, ReplayResult* r) {
  static const std::vector<Bytes> kNone;
  const auto of = [](const auto& map, const char* channel) -> const std::vector<Bytes>& {
    const auto it = map.find(channel);
    return it == map.end() ? kNone : it->second;
  };
  r->identical = true;
  r->channels.clear();
  for (const char* channel : kMissionOutputChannels) {
    r->channels.push_back(Compare(channel, of(recorded, channel), of(replayed, channel)));
    r->identical = r->identical && r->channels.back().first_difference < 0;
  }
}

// A log's mission outputs, per channel in order; its problems appended to r->log_problem, its
// events counted in r->events and, if `times`, its first and last event times kept.
Expected<std::map<std::string, std::vector<Bytes>>> ReadOutputs(const std::string& path, bool times,
                                                                ReplayResult* r) {
  auto log = OpenLog(path);
  if (!log) return log.error();
  std::map<std::string, std::vector<Bytes>> outputs;
  std::int64_t events = 0;
  bus::LogEvent e;
  while (log->Next(&e)) {
    if (times && events == 0) r->first_event_us = e.utime;
    if (times) r->last_event_us = e.utime;
    ++events;
    ++r->events;
    if (IsOutput(e.channel)) outputs[e.channel].push_back(e.data);
  }
  if (const std::string problem = LogProblem(*log, events); !problem.empty())
    r->log_problem += (r->log_problem.empty() ? "" : "; ") + problem;
  return outputs;
}

}  // namespace

Expected<ReplayResult> CompareMissionLogs(const std::string& recorded_log,
                                          const std::string& replayed_log) {
  ReplayResult r;
  auto recorded = ReadOutputs(recorded_log, true, &r);
  if (!recorded) return recorded.error();
  auto replayed = ReadOutputs(replayed_log, false, &r);
  if (!replayed) return replayed.error();
  CompareChannels(*recorded, *replayed, &r);
  return r;
}

Expected<ReplayResult> ReplayMissionLog(const std::string& log_path,
                                        std::unique_ptr<MissionManager> manager,
                                        const ReplayOptions& options) {
  auto log = OpenLog(log_path);
  if (!log) return log.error();
  lcm::LCM lcm("memq://");
  if (!lcm.good()) return MakeError(ErrorCode::kFailedPrecondition, "memq:// LCM failed");
  MissionNodeOptions no;
  no.lockstep = false;  // follows the recorded steps; nobody waits for its answers
  no.verbose = options.verbose;
  auto node = MissionNode::Create(&lcm, std::move(manager), no);
  if (!node) return node.error();
  while (lcm.handleTimeout(0) > 0) {
  }
  OutputCapture capture(&lcm);
  TimeUs event_us = 0;
  std::unique_ptr<bus::LogRecorder> recorder;
  if (!options.output_log.empty()) {
    std::string outputs;  // LCM anchors the pattern: (A|B|…)
    for (const char* c : kMissionOutputChannels)
      outputs += std::string(outputs.empty() ? "(" : "|") + c;
    outputs += ")";
    auto created = bus::LogRecorder::Create(
        &lcm, options.output_log, [&event_us] { return event_us; }, outputs);
    if (!created) return created.error();
    recorder = std::move(*created);
  }

  ReplayResult r;
  std::map<std::string, std::vector<Bytes>> recorded;
  SeqGaps gaps;
  bus::LogEvent e;  // reused: its data vector grows to the largest message, then stays
  while (log->Next(&e)) {
    if (r.events++ == 0) r.first_event_us = e.utime;
    r.last_event_us = event_us = e.utime;
    if (IsOutput(e.channel)) {
      recorded[e.channel].push_back(e.data);
      continue;
    }
    // As palace_mission on the bus, the replay ends with the mission: what the log holds after
    // that (palace_sim flying on, the logger's tail) is not the mission's.
    const Phase phase = (*node)->manager().phase();
    if (!IsInput(e.channel) || phase == Phase::kLanded || phase == Phase::kAborted) continue;
    if (e.channel == bus::kSimStepChannel) {
      palace::sim_step_t step;
      if (msgs::DecodeMessage(e.data.data(), e.data.size(), &step) && step.seq >= 0) ++r.steps;
    }
    ++r.inputs;
    gaps.Add(e.channel, e.data.data(), e.data.size());
    lcm.publish(e.channel, e.data.data(), static_cast<unsigned int>(e.data.size()));
    while (lcm.handleTimeout(0) > 0) {
    }
    if (!(*node)->failure().empty()) break;
  }
  r.log_problem = LogProblem(*log, r.events);
  r.input_seq_gaps = gaps.gaps();
  if (r.steps == 0)
    return MakeError(ErrorCode::kInsufficientData,
                     log_path + ": no palace_sim step (" + bus::kSimStepChannel +
                         ") in the log: nothing drives the mission's cycle" +
                         (r.log_problem.empty() ? "" : "; " + r.log_problem));
  CompareChannels(recorded, capture.messages(), &r);
  const MissionManager& m = (*node)->manager();
  r.phase = m.phase();
  r.text = m.text();
  r.failure = (*node)->failure();
  r.cycles = (*node)->timing().cycles;
  r.node_events = (*node)->events();
  if (recorder && !recorder->failure().empty() && r.failure.empty())
    r.failure = recorder->failure();
  return r;
}

}  // namespace palace::mission
