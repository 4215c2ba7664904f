#include "palace/drivers/rangefinder_driver.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace palace::drivers {

Expected<RangefinderDriver> RangefinderDriver::Open(const RangefinderDriverOptions& options) {
  if (!(options.stall_s > 0 && options.stall_s <= 60) || !(options.latency_s >= 0))
    return Error{ErrorCode::kInvalidArgument,
                 "rangefinder: the stall time must be in (0, 60] s and the latency >= 0 s"};
  auto parser = RangefinderParser::Create(options.protocol);
  if (!parser) return parser.error();
  auto port = SerialPort::Open(options.device, options.serial);
  if (!port) return port.error();
  RangefinderDriver driver(options, std::move(*port), std::move(*parser));
  driver.m_buffer.resize(4096);
  driver.m_readings.reserve(256);
  driver.m_last_byte_us = MonotonicNowUs();
  return driver;
}

double RangefinderDriver::byte_us() const {
  return 1e6 * kSerialBitsPerByte / m_options.serial.baud;
}

Status RangefinderDriver::Poll(int timeout_ms, std::vector<StampedRangeReading>* out) {
  out->clear();
  if (!m_port) return Error{ErrorCode::kFailedPrecondition, m_options.device + ": not connected"};
  auto n = m_port->Read(m_buffer.data(), m_buffer.size(), timeout_ms);
  const TimeUs now = MonotonicNowUs();
  if (!n) {
    m_port.reset();
    m_parser.Resynchronise();
    ++m_counts.disconnects;
    return n.error();
  }
  if (*n == 0) {
    if (!m_stalled && UsToSeconds(now - m_last_byte_us) >= m_options.stall_s) {
      m_stalled = true;
      ++m_counts.stalls;
      m_parser.Resynchronise();
    }
    return Status::Ok();
  }
  m_stalled = false;
  const TimeUs previous_read = m_last_byte_us;
  m_last_byte_us = now;
  m_parser.Feed(m_buffer.data(), *n, &m_readings);
  // The last byte read arrived about now, earlier ones a byte time apart before it, but none
  // before the previous read (a pty, or a USB adapter's buffer, delivers faster than the baud);
  // the measurement was the line's time on the wire and the device's latency before its
  // terminator. Stamps never go back.
  const double per_byte = byte_us();
  for (const RangefinderReading& r : m_readings) {
    const auto after_us = static_cast<double>(*n - 1 - r.end) * per_byte;
    const TimeUs arrival =
        std::max(previous_read, now - static_cast<TimeUs>(std::llround(after_us)));
    const double wire_us = r.line_bytes * per_byte + m_options.latency_s * 1e6;
    const TimeUs t =
        std::max(arrival - static_cast<TimeUs>(std::llround(wire_us)), m_last_stamp_us);
    m_last_stamp_us = t;
    out->push_back({t, r});
  }
  return Status::Ok();
}

Status RangefinderDriver::Reconnect() {
  auto port = SerialPort::Open(m_options.device, m_options.serial);
  if (!port) return port.error();
  m_port.emplace(std::move(*port));
  m_parser.Resynchronise();
  m_last_byte_us = MonotonicNowUs();
  m_stalled = false;
  ++m_counts.reconnects;
  return Status::Ok();
}

}  // namespace palace::drivers
