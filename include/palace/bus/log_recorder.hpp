// Records every message on an lcm::LCM into an LCM event log, as lcm-logger does, from inside
// the process: on memq:// (the whole simulated mission in one process, which lcm-logger cannot
// hear) nothing is lost and each event carries the clock the caller chooses — the simulated
// time in palace_mission --simulate, so that the same seed writes the same log to the byte.
// The log reads back with lcm-logplayer, palace_log and palace_mission --replay (docs/logs.md).
#pragma once

#include <cstdint>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"

namespace palace::bus {

class LogRecorder {
 public:
  // now_us: each event's timestamp (µs), called as the message is handled. channel_regex:
  // which channels (LCM's subscribe regex). The file is created, or refused if it exists.
  static Expected<std::unique_ptr<LogRecorder>> Create(lcm::LCM* lcm, const std::string& path,
                                                       std::function<TimeUs()> now_us,
                                                       const std::string& channel_regex = ".*");
  ~LogRecorder();
  LogRecorder(const LogRecorder&) = delete;
  LogRecorder& operator=(const LogRecorder&) = delete;

  std::int64_t events() const { return m_events; }
  std::int64_t bytes() const { return m_bytes; }
  // The first write that failed (a full disk), empty if none; later events are not written.
  const std::string& failure() const { return m_failure; }

 private:
  LogRecorder(lcm::LCM* lcm, std::function<TimeUs()> now_us)
      : m_lcm(lcm), m_now_us(std::move(now_us)) {}
  void OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM* m_lcm;
  std::function<TimeUs()> m_now_us;
  std::unique_ptr<lcm::LogFile> m_log;
  std::string m_path;
  lcm::Subscription* m_subscription = nullptr;
  std::int64_t m_events = 0, m_bytes = 0;
  std::string m_failure;
};

}  // namespace palace::bus
