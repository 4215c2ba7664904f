// The compressed stream for the ground (the thesis's JPEGTX): the left image as JPEG at no more
// than a rate and no larger than a size, for a radio link that carries far less than the
// onboard bus. The policy is pure: which frames to send (the rate gate) and at which JPEG
// quality and scale (1, 1/2, 1/4) to encode them so that they fit, starting from the setting
// that fitted last, and stepping quality back up once a frame fits with room to spare.
#pragma once

#include <cstddef>
#include <string>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"

namespace palace::drivers {

struct GroundStreamOptions {
  double rate_hz = 1.0;            // frames per second at most (> 0)
  std::size_t max_bytes = 30'000;  // one JPEG at most
  int quality = 60;                // the starting (and highest) JPEG quality, 1 … 100
  int min_quality = 10;            // below it the scale is halved instead
};

struct GroundStreamCounts {
  long sent = 0;
  long skipped_rate = 0;  // frames the rate gate passed over
  long too_large = 0;     // no setting fitted: not sent
  long reencodes = 0;     // encodings beyond the first of a sent frame
};

// One encoding tried: the JPEG quality and the image's scale divisor (1, 2 or 4).
struct GroundSetting {
  int quality = 60;
  int scale_div = 1;
};

class GroundStreamPolicy {
 public:
  static Expected<GroundStreamPolicy> Create(const GroundStreamOptions& options);

  // Whether a frame stamped t_us is due (one per 1 / rate_hz); counts the others skipped.
  bool Due(TimeUs t_us);
  // Encodes with encode(GroundSetting) → Expected<std::size_t> (the bytes it made) from the
  // last setting that fitted, lowering quality by 10 to min_quality, then halving the scale,
  // until the result fits max_bytes. Returns the setting used, or an error when none fitted
  // (counted too_large) or the encoder failed.
  template <typename Encode>
  Expected<GroundSetting> Encode(Encode&& encode);
  const GroundStreamCounts& counts() const { return m_counts; }

 private:
  explicit GroundStreamPolicy(const GroundStreamOptions& options)
      : m_options(options), m_setting{options.quality, 1} {}
  bool Lower(GroundSetting* s) const;
  GroundStreamOptions m_options;
  GroundSetting m_setting;
  GroundStreamCounts m_counts;
  TimeUs m_next_us = 0;
  bool m_started = false;
};

template <typename EncodeFn>
Expected<GroundSetting> GroundStreamPolicy::Encode(EncodeFn&& encode) {
  GroundSetting s = m_setting;
  for (bool first = true;; first = false) {
    if (!first) ++m_counts.reencodes;
    Expected<std::size_t> bytes = encode(s);
    if (!bytes) return bytes.error();
    if (*bytes <= m_options.max_bytes) {
      // Fitted. With half the budget to spare, try one step better next time.
      m_setting = s;
      if (*bytes * 2 < m_options.max_bytes) {
        if (m_setting.scale_div > 1) {
          m_setting.scale_div /= 2;
          m_setting.quality = m_options.min_quality;
        } else if (m_setting.quality < m_options.quality) {
          m_setting.quality = m_setting.quality + 10 > m_options.quality ? m_options.quality
                                                                         : m_setting.quality + 10;
        }
      }
      ++m_counts.sent;
      return s;
    }
    if (!Lower(&s)) {
      ++m_counts.too_large;
      return MakeError(ErrorCode::kUnsupported,
                       "ground JPEG over " + std::to_string(m_options.max_bytes) +
                           " bytes even at quality " + std::to_string(m_options.min_quality) +
                           " and 1/4 scale");
    }
  }
}

}  // namespace palace::drivers
