#include "palace/drivers/ground_stream.hpp"

#include <string>

namespace palace::drivers {

Expected<GroundStreamPolicy> GroundStreamPolicy::Create(const GroundStreamOptions& o) {
  if (!(o.rate_hz > 0) || o.rate_hz > 1000)
    return MakeError(ErrorCode::kInvalidArgument, "ground rate must be in (0, 1000] Hz");
  if (o.max_bytes < 256)
    return MakeError(ErrorCode::kInvalidArgument, "ground max bytes must be ≥ 256");
  if (o.quality < 1 || o.quality > 100 || o.min_quality < 1 || o.min_quality > o.quality)
    return MakeError(ErrorCode::kInvalidArgument,
                     "ground quality must be 1 .. 100 and min quality 1 .. quality, got " +
                         std::to_string(o.quality) + " and " + std::to_string(o.min_quality));
  return GroundStreamPolicy(o);
}

bool GroundStreamPolicy::Due(TimeUs t_us) {
  const auto period_us = static_cast<TimeUs>(1e6 / m_options.rate_hz);
  if (m_started && t_us < m_next_us) {
    ++m_counts.skipped_rate;
    return false;
  }
  // The next slot from this frame's, not from the previous slot: a gap does not make a burst.
  m_next_us = (m_started && t_us - m_next_us < period_us ? m_next_us : t_us) + period_us;
  m_started = true;
  return true;
}

bool GroundStreamPolicy::Lower(GroundSetting* s) const {
  if (s->quality > m_options.min_quality) {
    s->quality = s->quality - 10 < m_options.min_quality ? m_options.min_quality : s->quality - 10;
    return true;
  }
  if (s->scale_div < 4) {
    s->scale_div *= 2;
    s->quality = m_options.quality;
    return true;
  }
  return false;
}

}  // namespace palace::drivers
