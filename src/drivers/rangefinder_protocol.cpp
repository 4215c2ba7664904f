#include "palace/drivers/rangefinder_protocol.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

namespace palace::drivers {
namespace {

bool IsTerminator(std::uint8_t b) {
  return b == '\r' || b == '\n';
}
bool IsPrintable(char c) {
  return c >= 0x20 && c < 0x7f;
}
bool IsLower(char c) {
  return c >= 'a' && c <= 'z';
}
bool IsUpper(char c) {
  return c >= 'A' && c <= 'Z';
}

// A decimal number filling the whole of text ('+' allowed, as the device may print it).
bool ParseNumber(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(*value);
}

}  // namespace

Status ValidateRangefinderProtocolOptions(const RangefinderProtocolOptions& o) {
  if (!(o.min_range_m >= 0 && o.max_range_m > o.min_range_m && std::isfinite(o.max_range_m)))
    return MakeError(ErrorCode::kInvalidArgument,
                     "rangefinder: the range limits must be 0 <= min < max, finite");
  if (o.max_line_bytes < 8 || o.max_line_bytes > 255)
    return MakeError(
        ErrorCode::kInvalidArgument,
        "rangefinder: max line bytes must be 8..255, got " + std::to_string(o.max_line_bytes));
  return Status::Ok();
}

Expected<RangefinderParser> RangefinderParser::Create(const RangefinderProtocolOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateRangefinderProtocolOptions(options));
  return RangefinderParser(options);
}

void RangefinderParser::Resynchronise() {
  if (m_length > 0 && !m_discarding) ++m_counts.malformed;
  m_length = 0;
  m_discarding = false;
}

void RangefinderParser::Feed(const std::uint8_t* data, std::size_t size,
                             std::vector<RangefinderReading>* readings) {
  readings->clear();
  m_counts.bytes += static_cast<long>(size);
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t b = data[i];
    if (!IsTerminator(b)) {
      if (m_discarding) continue;
      if (m_length >= m_options.max_line_bytes) {  // no terminator in sight: noise
        ++m_counts.overlong;
        m_discarding = true;
        m_length = 0;
        continue;
      }
      m_line[static_cast<std::size_t>(m_length++)] = static_cast<char>(b);
      continue;
    }
    // A terminator: CR LF's second half, or an empty line, ends nothing.
    if (m_discarding) {
      m_discarding = false;
      continue;
    }
    if (m_length == 0) continue;
    ++m_counts.lines;
    RangefinderReading reading;
    reading.end = i;
    reading.line_bytes = m_length + 1;
    if (ParseLine(&reading)) readings->push_back(reading);
    m_length = 0;
  }
}

bool RangefinderParser::ParseLine(RangefinderReading* reading) {
  const std::string_view line(m_line.data(), static_cast<std::size_t>(m_length));
  for (const char c : line)
    if (!IsPrintable(c)) {
      ++m_counts.malformed;
      return false;
    }
  if (line.front() == 'm') {  // a device message: status, never a range
    const bool text = line.size() > 1 && IsUpper(line[1]);
    ++(text ? m_counts.messages : m_counts.malformed);
    return false;
  }
  bool have_range = false, have_amplitude = false, no_return = false;
  double range = 0, amplitude = 0;
  std::size_t start = 0;
  while (start <= line.size()) {
    std::size_t stop = line.find(';', start);
    if (stop == std::string_view::npos) stop = line.size();
    const std::string_view block = line.substr(start, stop - start);
    start = stop + 1;
    if (block.size() < 2 || !IsLower(block[0])) {
      ++m_counts.malformed;
      return false;
    }
    const char id = block[0];
    const std::string_view value = block.substr(1);
    const bool status = IsUpper(value[0]);
    if (id == 'r') {
      if (have_range || no_return) break;  // a second range block: malformed below
      if (status) {
        no_return = true;
      } else if (!ParseNumber(value, &range)) {
        break;
      } else {
        have_range = true;
      }
    } else if (id == 'a') {
      if (have_amplitude || status || !ParseNumber(value, &amplitude) || amplitude < 0 ||
          amplitude > 255)
        break;
      have_amplitude = true;
    }
    if (stop == line.size()) {  // every block read
      if (!have_range && !no_return) break;
      reading->intensity = have_amplitude ? amplitude / 255.0 : 0.0;
      if (no_return || range < m_options.min_range_m || range > m_options.max_range_m) {
        if (!no_return) ++m_counts.out_of_range;
        ++m_counts.no_returns;
        reading->valid = false;
        return true;
      }
      ++m_counts.ranges;
      reading->valid = true;
      reading->range_m = range;
      return true;
    }
  }
  ++m_counts.malformed;
  return false;
}

}  // namespace palace::drivers
