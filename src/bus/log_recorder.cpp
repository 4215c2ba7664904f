#include "palace/bus/log_recorder.hpp"

#include <filesystem>

namespace palace::bus {

Expected<std::unique_ptr<LogRecorder>> LogRecorder::Create(lcm::LCM* lcm, const std::string& path,
                                                           std::function<TimeUs()> now_us,
                                                           const std::string& channel_regex) {
  if (lcm == nullptr || !lcm->good())
    return MakeError(ErrorCode::kFailedPrecondition, "log recorder: LCM is not usable");
  if (!now_us) return MakeError(ErrorCode::kInvalidArgument, "log recorder: no clock given");
  std::error_code ec;
  if (std::filesystem::exists(path, ec))
    return MakeError(ErrorCode::kInvalidArgument, path + ": exists; a log is never overwritten");
  std::unique_ptr<LogRecorder> r(new LogRecorder(lcm, std::move(now_us)));
  r->m_log = std::make_unique<lcm::LogFile>(path, "w");
  if (!r->m_log->good())
    return MakeError(ErrorCode::kIoError, path + ": cannot create the log file");
  r->m_path = path;
  r->m_subscription = lcm->subscribe(channel_regex, &LogRecorder::OnMessage, r.get());
  if (r->m_subscription == nullptr)
    return MakeError(ErrorCode::kInvalidArgument,
                     "log recorder: LCM refused the channel pattern '" + channel_regex + "'");
  return r;
}

LogRecorder::~LogRecorder() {
  if (m_subscription != nullptr) m_lcm->unsubscribe(m_subscription);
}

void LogRecorder::OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (!m_failure.empty()) return;
  lcm::LogEvent event{};
  event.eventnum = m_events;
  event.timestamp = m_now_us();
  event.channel = channel;
  event.datalen = static_cast<std::int32_t>(rbuf->data_size);
  event.data = rbuf->data;
  if (m_log->writeEvent(&event) != 0) {
    m_failure = m_path + ": writing event " + std::to_string(m_events) + " failed";
    return;
  }
  ++m_events;
  m_bytes += event.datalen;
}

}  // namespace palace::bus
