// The palace message types a log may hold (every lcmtypes/palace/*.lcm), known by their LCM
// fingerprint, with their fields for CSV and for comparing two messages field by field.
//
// A message's bytes are untrusted: before LCM's generated decode runs (which trusts a length
// field enough to resize a vector to it), the bytes are walked field by field and every
// length checked against what is left, so a hostile message is refused, never allocated.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace palace::tools::log {

// One column of a flattened message: {"p_inertial_m_0", "1.5"}. Values are CSV-ready: numbers
// in their shortest exact form, strings quoted where RFC 4180 needs it.
struct Cell {
  std::string name, value;
};
using Row = std::vector<Cell>;
// The longest length seen of each variable-length array, by its column prefix ("waypoints",
// "waypoints_0_..." for one inside another), so that every row of a channel has the same
// columns: shorter arrays are padded with empty cells.
using ArrayShape = std::map<std::string, std::size_t>;

struct MessageType {
  std::string name;                 // "laser_range_t"
  std::int64_t fingerprint = 0;     // palace::X_t::getHash()
  std::vector<std::string> fields;  // its fields, in the .lcm's order
  // The message in `data` (fingerprint first) checked, decoded and flattened, arrays padded
  // to *pad_to's lengths when given; the lengths of its arrays recorded in *seen when given.
  // An error says why the bytes are not a message of this type.
  Expected<Row> (*flatten)(const std::uint8_t* data, std::size_t size, const ArrayShape* pad_to,
                           ArrayShape* seen);
  // The columns of a message of this type with arrays of *pad_to's lengths, values empty.
  Row (*blank)(const ArrayShape& pad_to);
};

// Every palace type, in lcmtypes/palace's alphabetical order.
const std::vector<MessageType>& MessageTypes();
const MessageType* FindMessageType(std::int64_t fingerprint);

// The fingerprint in a message's first 8 bytes; none when it is shorter.
std::optional<std::int64_t> Fingerprint(const std::vector<std::uint8_t>& data);
std::string FingerprintHex(std::int64_t fingerprint);  // "0x0123456789abcdef"

// A stereo pair's bytes checked and decoded (then bus::DecodeStereoPair checks its images).
Status DecodeStereoPairMessage(const std::vector<std::uint8_t>& data,
                               palace::stereo_image_pair_t* out);

// A CSV field: as it is, or in double quotes (inner quotes doubled) when it holds a comma, a
// quote, a line break or leading/trailing space (RFC 4180).
std::string CsvField(std::string_view text);

}  // namespace palace::tools::log
