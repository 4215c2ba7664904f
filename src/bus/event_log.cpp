#include "palace/bus/event_log.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace palace::bus {
namespace {

constexpr std::uint32_t kEventMarker = 0xEDA1DA01u;
// LCM's own reader refuses channel names this long; LCM allows 63 characters.
constexpr std::int32_t kMaxChannelBytes = 1000;
constexpr std::size_t kEventHeaderBytes = 8 + 8 + 4 + 4;  // after the marker

std::uint64_t BigEndian(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i)
    v = (v << 8) | p[i];
  return v;
}

void PutBigEndian(std::uint64_t v, int n, std::uint8_t* p) {
  for (int i = n - 1; i >= 0; --i, v >>= 8)
    p[i] = static_cast<std::uint8_t>(v & 0xFF);
}

}  // namespace

Expected<EventLogReader> EventLogReader::Open(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return MakeError(ErrorCode::kInvalidArgument, path + ": is a directory, not an LCM log");
  EventLogReader r;
  r.m_path = path;
  r.m_file.reset(std::fopen(path.c_str(), "rb"));
  if (!r.m_file)
    return MakeError(ErrorCode::kNotFound, path + ": cannot open (" + std::strerror(errno) + ")");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return MakeError(ErrorCode::kIoError, path + ": " + ec.message());
  r.m_size = size;
  return r;
}

bool EventLogReader::Read(void* out, std::size_t n) {
  const std::size_t got = std::fread(out, 1, n, m_file.get());
  m_offset += got;
  return got == n;
}

void EventLogReader::Problem(std::uint64_t offset, const std::string& message) {
  m_problems.push_back({offset, message});
}

bool EventLogReader::FindMarker() {
  const std::uint64_t start = m_offset;
  std::uint32_t window = 0;
  for (std::uint64_t n = 0;; ++n) {
    const int c = std::fgetc(m_file.get());
    if (c == EOF) {
      const std::uint64_t skipped = m_offset - start;
      if (skipped > 0 && !m_after_cut)
        Problem(start,
                start == 0
                    ? "no LCM event in its " + std::to_string(skipped) + " bytes (not an LCM log?)"
                    : "the last " + std::to_string(skipped) + " bytes are not an LCM event");
      return false;
    }
    ++m_offset;
    window = (window << 8) | static_cast<std::uint32_t>(c);
    if (n >= 3 && window == kEventMarker) {
      m_after_cut = false;
      if (const std::uint64_t skipped = m_offset - 4 - start; skipped > 0)
        Problem(start, std::to_string(skipped) + " bytes without an event marker skipped");
      return true;
    }
  }
}

bool EventLogReader::Next(LogEvent* event) {
  for (;;) {
    if (!FindMarker()) return false;
    const std::uint64_t marker = m_offset - 4;
    std::uint8_t header[kEventHeaderBytes];
    if (!Read(header, sizeof header)) {
      Problem(marker, "the last event is cut short (in its header)");
      return false;
    }
    const auto channel_bytes = static_cast<std::int32_t>(BigEndian(header + 16, 4));
    const auto data_bytes = static_cast<std::int32_t>(BigEndian(header + 20, 4));
    const std::uint64_t left = m_size > m_offset ? m_size - m_offset : 0;
    std::string bad;
    if (channel_bytes <= 0 || channel_bytes > kMaxChannelBytes)
      bad = "impossible channel length " + std::to_string(channel_bytes);
    else if (data_bytes < 0)
      bad = "impossible data length " + std::to_string(data_bytes);
    else if (static_cast<std::uint64_t>(channel_bytes) + static_cast<std::uint64_t>(data_bytes) >
             left)
      bad = "cut short: it needs " + std::to_string(channel_bytes + std::int64_t{data_bytes}) +
            " bytes, the file has " + std::to_string(left) + " more";
    if (bad.empty()) {
      event->channel.resize(static_cast<std::size_t>(channel_bytes));
      event->data.resize(static_cast<std::size_t>(data_bytes));
      if (!Read(event->channel.data(), event->channel.size()) ||
          !Read(event->data.data(), event->data.size())) {
        Problem(marker, "the event is cut short (the file shrank while read?)");
        return false;
      }
      event->eventnum = static_cast<std::int64_t>(BigEndian(header, 8));
      event->utime = static_cast<std::int64_t>(BigEndian(header + 8, 8));
      event->offset = marker;
      return true;
    }
    // Damage: search again from just after this marker (a cut event's bytes are not
    // reported a second time as trailing bytes).
    m_after_cut = bad.rfind("cut short", 0) == 0;
    Problem(marker, "event " + std::to_string(static_cast<std::int64_t>(BigEndian(header, 8))) +
                        ": " + bad);
    if (std::fseek(m_file.get(), static_cast<long>(marker + 1), SEEK_SET) != 0) return false;
    m_offset = marker + 1;
  }
}

std::string EventLogReader::ProblemText() const {
  std::string text = m_path + ":";
  for (std::size_t i = 0; i < m_problems.size(); ++i)
    text += (i ? "; offset " : " offset ") + std::to_string(m_problems[i].offset) + ": " +
            m_problems[i].message;
  return text;
}

Expected<EventLogWriter> EventLogWriter::Create(const std::string& path) {
  EventLogWriter w;
  w.m_path = path;
  w.m_file.reset(std::fopen(path.c_str(), "wb"));
  if (!w.m_file)
    return MakeError(ErrorCode::kIoError, path + ": cannot write (" + std::strerror(errno) + ")");
  return w;
}

Status EventLogWriter::Write(const LogEvent& event) {
  std::uint8_t header[4 + kEventHeaderBytes];
  PutBigEndian(kEventMarker, 4, header);
  PutBigEndian(static_cast<std::uint64_t>(m_next_eventnum++), 8, header + 4);
  PutBigEndian(static_cast<std::uint64_t>(event.utime), 8, header + 12);
  PutBigEndian(event.channel.size(), 4, header + 20);
  PutBigEndian(event.data.size(), 4, header + 24);
  std::FILE* f = m_file.get();
  if (std::fwrite(header, 1, sizeof header, f) != sizeof header ||
      std::fwrite(event.channel.data(), 1, event.channel.size(), f) != event.channel.size() ||
      std::fwrite(event.data.data(), 1, event.data.size(), f) != event.data.size())
    return MakeError(ErrorCode::kIoError, m_path + ": write failed (" + std::strerror(errno) + ")");
  return Status::Ok();
}

Status EventLogWriter::Close() {
  std::FILE* f = m_file.release();
  if (f == nullptr) return Status::Ok();
  const bool flushed = std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !flushed)
    return MakeError(ErrorCode::kIoError, m_path + ": write failed (" + std::strerror(errno) + ")");
  return Status::Ok();
}

}  // namespace palace::bus
