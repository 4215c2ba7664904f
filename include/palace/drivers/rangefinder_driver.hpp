// The laser rangefinder on its serial line: bytes read with bounded waits, parsed
// (rangefinder_protocol.hpp), each reading stamped at its measurement on CLOCK_MONOTONIC, a
// stalled line and a lost device counted. palace_rangefinder publishes what it yields.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/rangefinder_protocol.hpp"
#include "palace/drivers/serial_port.hpp"

namespace palace::drivers {

struct RangefinderDriverOptions {
  std::string device;  // e.g. /dev/ttyS0, a USB adapter's /dev/ttyUSB0, a pty's slave
  SerialOptions serial;
  RangefinderProtocolOptions protocol;
  // No byte for this long while the device should be streaming: the line has stalled; a partial
  // line is dropped (it would otherwise be joined to whatever comes after the stall).
  double stall_s = 0.5;
  // The device's own delay from measurement to the first byte of its result (0: unknown).
  double latency_s = 0;
};

// A reading stamped at its measurement: the arrival of its line's terminator (none before the
// previous read), less the line's time on the wire and the device's latency; never before the
// previous reading's stamp.
struct StampedRangeReading {
  TimeUs t_us = 0;  // CLOCK_MONOTONIC
  RangefinderReading reading;
};

struct RangefinderDriverCounts {
  long stalls = 0;       // silences of stall_s or more
  long disconnects = 0;  // the device lost
  long reconnects = 0;   // opened again
};

class RangefinderDriver {
 public:
  static Expected<RangefinderDriver> Open(const RangefinderDriverOptions& options);

  // Waits at most timeout_ms for bytes; the readings their lines completed are appended to
  // *out (cleared first). An error when the device is lost: the port is closed, and Reconnect
  // tries to open it again.
  Status Poll(int timeout_ms, std::vector<StampedRangeReading>* out);
  // Opens the device again after a loss (the parser resynchronised); an error while it is
  // still missing.
  Status Reconnect();
  bool connected() const { return m_port.has_value(); }

  const RangefinderCounts& protocol_counts() const { return m_parser.counts(); }
  const RangefinderDriverCounts& counts() const { return m_counts; }
  // Microseconds one byte takes on the wire.
  double byte_us() const;

 private:
  RangefinderDriver(RangefinderDriverOptions options, SerialPort port, RangefinderParser parser)
      : m_options(std::move(options)), m_port(std::move(port)), m_parser(std::move(parser)) {}
  RangefinderDriverOptions m_options;
  std::optional<SerialPort> m_port;
  RangefinderParser m_parser;
  RangefinderDriverCounts m_counts;
  std::vector<RangefinderReading> m_readings;
  std::vector<std::uint8_t> m_buffer;
  TimeUs m_last_byte_us = 0;  // the last read that returned bytes
  TimeUs m_last_stamp_us = 0;
  bool m_stalled = false;
};

}  // namespace palace::drivers
