// LCM event logs (the files lcm-logger, lcm::LogFile and file:// LCM write) read as untrusted
// bytes, and written. LCM 1.3's own reader stops without a word at the first damage, and drops
// the last good event when anything follows it that is not an event; this one says where the
// damage is, skips it and goes on, and never allocates more than the file holds. palace_log and
// palace_mission --replay read logs with it.
//
// An event on disk (big-endian): the marker 0xEDA1DA01, event number int64, timestamp int64
// (µs since the epoch, when it was received), channel length int32, data length int32, the
// channel's bytes, the data (the message: its 8-byte fingerprint, then its fields).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::bus {

struct LogEvent {
  std::int64_t eventnum = 0;
  std::int64_t utime = 0;    // the event's timestamp, µs
  std::uint64_t offset = 0;  // of its marker in the file
  std::string channel;
  std::vector<std::uint8_t> data;
};

// Damage found in a log: where it starts and what it is.
struct LogProblem {
  std::uint64_t offset = 0;
  std::string message;
};

class EventLogReader {
 public:
  // Errors name the path: missing, a directory, unreadable.
  static Expected<EventLogReader> Open(const std::string& path);

  // The next event into *event; false at the end of the file. Damage on the way (bytes that
  // are not an event, an impossible header, an event cut short) is added to problems() and
  // skipped by searching for the next marker.
  bool Next(LogEvent* event);

  const std::vector<LogProblem>& problems() const { return m_problems; }
  // Every problem as one text: "LOG: offset N: ...; offset M: ...".
  std::string ProblemText() const;
  const std::string& path() const { return m_path; }
  std::uint64_t size_bytes() const { return m_size; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  bool Read(void* out, std::size_t n);
  bool FindMarker();  // to just after the next marker; false at the end of the file
  void Problem(std::uint64_t offset, const std::string& message);

  std::string m_path;
  std::unique_ptr<std::FILE, Closer> m_file;
  std::uint64_t m_size = 0, m_offset = 0;
  std::vector<LogProblem> m_problems;
  bool m_after_cut = false;  // the last problem was an event cut short
};

// Writes events with their timestamps as given, numbered from 0 (as lcm-logger numbers them).
class EventLogWriter {
 public:
  static Expected<EventLogWriter> Create(const std::string& path);
  Status Write(const LogEvent& event);
  Status Close();  // flushed and closed: a full disk is an error here at the latest

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string m_path;
  std::unique_ptr<std::FILE, Closer> m_file;
  std::int64_t m_next_eventnum = 0;
};

}  // namespace palace::bus
