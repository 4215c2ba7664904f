// The laser rangefinder's serial output (thesis §3.1: a Riegl LD90-3 on the helicopter), parsed
// byte by byte from an untrusted line: every byte may be noise, a frame may be cut short, the
// line may stall or the device reset mid-frame. Only a complete, well-formed result becomes a
// range; everything else is counted.
//
// The ASCII result string follows Riegl's published convention for its rangefinders' serial
// result output (the LD90-3's own manual is not available here; docs/drivers.md says what is
// assumed): one result per line, terminated by CR, LF or CR LF; blocks separated by ';', each
// starting with a lower-case identifier — 'r' the range in metres, 'a' the return amplitude
// (0–255), others (quality 'q', timer 't') skipped; a block whose identifier is followed by a
// letter rather than a number is status ("rNO_TARGET": no return); a line starting with 'm' is
// a device message ("mERROR:LOW_BATT"). For example "r12.345;a138\r\n".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::drivers {

struct RangefinderProtocolOptions {
  double min_range_m = 0.5;    // closer results are out of range (no return)
  double max_range_m = 150.0;  // the LD90-3's range on natural targets
  int max_line_bytes = 64;     // a longer line is noise or a lost terminator: discarded
};
Status ValidateRangefinderProtocolOptions(const RangefinderProtocolOptions& options);

// One result line's outcome.
struct RangefinderReading {
  bool valid = false;    // a range within the limits; false: no return / out of range
  double range_m = 0;    // meaningful when valid
  double intensity = 0;  // amplitude / 255, 0 when not given
  std::size_t end = 0;   // index, in the chunk fed, of the line's terminator
  int line_bytes = 0;    // the line's length with its terminator (its time on the wire)
};

struct RangefinderCounts {
  long bytes = 0, lines = 0;
  long ranges = 0;        // valid readings
  long no_returns = 0;    // status in the range block, or a range outside the limits
  long out_of_range = 0;  // of those, numbers outside [min, max]
  long messages = 0;      // device messages ('m' lines)
  long malformed = 0;     // lines that are none of these (bad bytes, numbers or blocks)
  long overlong = 0;      // lines discarded for passing max_line_bytes
};

class RangefinderParser {
 public:
  static Expected<RangefinderParser> Create(const RangefinderProtocolOptions& options = {});

  // Parses a chunk of bytes as they came off the line; readings (valid ones and no-returns)
  // are appended to *readings (cleared first; no allocation once its capacity suffices). A
  // line cut by the chunk's end is kept for the next call.
  void Feed(const std::uint8_t* data, std::size_t size, std::vector<RangefinderReading>* readings);
  // Forgets a partial line (the device was reset, or the line stalled): it is counted as
  // malformed if anything was pending.
  void Resynchronise();

  const RangefinderCounts& counts() const { return m_counts; }

 private:
  explicit RangefinderParser(const RangefinderProtocolOptions& options) : m_options(options) {}
  // The line in m_line (without terminator) judged; true with *reading set for a reading.
  bool ParseLine(RangefinderReading* reading);
  RangefinderProtocolOptions m_options;
  RangefinderCounts m_counts;
  std::array<char, 256> m_line{};
  int m_length = 0;
  bool m_discarding = false;  // inside an overlong line, until its terminator
};

}  // namespace palace::drivers
