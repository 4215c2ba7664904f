// The Riegl rangefinder's serial protocol (palace/drivers/rangefinder_protocol.hpp). The first
// byte sets max_line_bytes (8 … 255), the second seeds how the rest is cut into chunks of 1 … 32
// bytes, as reads off the serial line would cut it, with a Resynchronise (a stall) now and then.
// Every reading must lie within the options' limits and the chunk it came from, and the counts
// must add up.
#include <cmath>
#include <vector>

#include "fuzz_support.hpp"
#include "palace/drivers/rangefinder_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::drivers;
  if (size < 2) return 0;
  RangefinderProtocolOptions options;
  options.max_line_bytes = 8 + data[0] % 248;
  std::uint32_t state = 0x9e3779b9u ^ data[1];
  const auto next = [&state] {  // xorshift32: reproducible chunking from one byte
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
  };
  auto parser = RangefinderParser::Create(options);
  PALACE_FUZZ_CHECK(parser.has_value());
  std::vector<RangefinderReading> readings;
  long total_readings = 0;
  for (std::size_t pos = 2; pos < size;) {
    const std::uint32_t r = next();
    const std::size_t chunk = std::min<std::size_t>(1 + r % 32, size - pos);
    parser->Feed(data + pos, chunk, &readings);
    for (const RangefinderReading& reading : readings) {
      PALACE_FUZZ_CHECK(reading.end < chunk);
      PALACE_FUZZ_CHECK(reading.line_bytes > 0);
      PALACE_FUZZ_CHECK(reading.intensity >= 0 && reading.intensity <= 1);
      if (reading.valid)
        PALACE_FUZZ_CHECK(std::isfinite(reading.range_m) &&
                          reading.range_m >= options.min_range_m &&
                          reading.range_m <= options.max_range_m);
    }
    total_readings += static_cast<long>(readings.size());
    pos += chunk;
    if ((r >> 8) % 16 == 0) parser->Resynchronise();
  }
  const RangefinderCounts& c = parser->counts();
  PALACE_FUZZ_CHECK(c.bytes == static_cast<long>(size - 2));
  PALACE_FUZZ_CHECK(c.ranges + c.no_returns == total_readings);
  PALACE_FUZZ_CHECK(c.out_of_range <= c.no_returns);
  return 0;
}
