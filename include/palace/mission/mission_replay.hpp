// A recorded mission replayed through the mission manager (palace_mission --replay LOG): the
// log's inputs (mission_node.hpp's kMissionInputChannels and palace_sim's steps) are fed, in
// the log's order, to a MissionNode on a private memq:// bus, one 10 Hz cycle per recorded
// step, each SLAD answer waited for in the cycle it was due (MissionManagerOptions::
// deterministic), and every output it publishes is compared with the one recorded on the same
// channel, in order, until the mission lands or aborts (where palace_mission ends).
//
// A log of a lock-step or --simulate mission (the node answered each step, so SLAD's answers
// came in their due cycles) replays to the same bytes on every output channel except two
// wall-clock fields, which are left out of the comparison: slad_result_t.processing_s (how
// long SLAD took on the machine) and the cycle-time tail of mission_status_t.text
// (" | cycle … ms, max …, missed …"). A real-time mission (--realtime, --wall-clock) took SLAD's
// answer in whichever cycle it was ready; its replay matches up to that answer and is reported
// as different after it. docs/logs.md.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/mission/mission_manager.hpp"

namespace palace::mission {

struct ReplayOptions {
  bool verbose = false;    // the node's events on stderr
  std::string output_log;  // the replay's own outputs, as an LCM log (empty: none)
};

// One output channel: the recorded messages against the replayed ones, in order.
struct ReplayChannel {
  std::string channel;
  std::int64_t recorded = 0, replayed = 0;
  std::int64_t identical = 0;          // pairs equal (but for the wall-clock fields)
  std::int64_t first_difference = -1;  // index of the first pair that differs; -1: none
  std::string difference;              // what differs there, or how the counts differ
};

struct ReplayResult {
  std::int64_t events = 0;  // read from the log
  std::int64_t inputs = 0;  // of them fed to the node (steps included)
  std::int64_t steps = 0;   // sim_step_t with seq ≥ 0
  std::int64_t cycles = 0;  // the 10 Hz cycles they ran
  TimeUs first_event_us = 0, last_event_us = 0;
  // Why the log's reading stopped before its end (a cut or corrupt file), empty if it did not.
  std::string log_problem;
  // Input messages the log misses, by the gaps in each input channel's seq (every palace
  // message counts its own; one publisher per input channel): a logger on udpm that could not
  // keep up. The replay cannot be the flight's where those mattered. Only channels with gaps.
  std::map<std::string, std::int64_t> input_seq_gaps;
  std::vector<ReplayChannel> channels;  // every kMissionOutputChannels entry, in that order
  bool identical = false;               // every channel: the same count and every pair equal
  Phase phase = Phase::kIdle;           // where the replayed mission ended
  std::string text;
  std::string failure;  // the node's fatal error, if any
  std::vector<std::pair<TimeUs, std::string>> node_events;
};

// manager: made from the recorded mission's plan and rig (a different plan or rig replays, and
// is reported as different). Errors: the log cannot be opened or holds no palace_sim step.
Expected<ReplayResult> ReplayMissionLog(const std::string& log_path,
                                        std::unique_ptr<MissionManager> manager,
                                        const ReplayOptions& options);

// The outputs of two logs of one mission compared as ReplayMissionLog compares them: the
// recorded flight's against a replay's recorded beside palace_mission --follow (lcm-logplayer
// on a bus; scripts/replay.sh). Only `channels`, `identical`, `events` (both logs'), the event
// times (the recorded log's) and `log_problem` are filled. Errors: a log cannot be opened.
Expected<ReplayResult> CompareMissionLogs(const std::string& recorded_log,
                                          const std::string& replayed_log);

}  // namespace palace::mission
