#include "palace/drivers/v4l2_logic.hpp"

#include <linux/videodev2.h>

#include <cstdio>
#include <limits>
#include <string>

namespace palace::drivers {

static_assert(kV4l2TimestampMask == V4L2_BUF_FLAG_TIMESTAMP_MASK);
static_assert(kV4l2TimestampMonotonic == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC);
static_assert(kV4l2TimestampSourceMask == V4L2_BUF_FLAG_TSTAMP_SRC_MASK);
static_assert(kV4l2TimestampSourceSoe == V4L2_BUF_FLAG_TSTAMP_SRC_SOE);
static_assert(Fourcc('G', 'R', 'E', 'Y') == V4L2_PIX_FMT_GREY);
static_assert(Fourcc('Y', 'U', 'Y', 'V') == V4L2_PIX_FMT_YUYV);

std::string FourccName(std::uint32_t fourcc) {
  std::string name(4, '?');
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    if (c >= 0x20 && c < 0x7f) name[static_cast<std::size_t>(i)] = c;
  }
  return name;
}

Expected<V4l2FormatChoice> ChooseV4l2Format(std::span<const std::uint32_t> offered) {
  for (const std::uint32_t f : offered)
    if (f == Fourcc('G', 'R', 'E', 'Y') || f == Fourcc('Y', '8', '0', '0'))
      return V4l2FormatChoice{f, CameraPixelFormat::kMono8};
  for (const std::uint32_t f : offered)
    if (f == Fourcc('Y', 'U', 'Y', 'V')) return V4l2FormatChoice{f, CameraPixelFormat::kYuyv};
  std::string names;
  for (const std::uint32_t f : offered)
    names += (names.empty() ? "" : ", ") + FourccName(f);
  return MakeError(ErrorCode::kUnsupported,
                   "the device offers none of GREY, Y800, YUYV (it offers: " +
                       (names.empty() ? std::string("nothing") : names) + ")");
}

Expected<V4l2BufferRing> V4l2BufferRing::Create(int n_buffers) {
  if (n_buffers < 1 || n_buffers > 32)
    return MakeError(ErrorCode::kInvalidArgument,
                     "V4L2 buffers must be 1 .. 32, got " + std::to_string(n_buffers));
  return V4l2BufferRing(n_buffers);
}

void V4l2BufferRing::QueueAll() {
  for (auto& q : m_queued)
    q = 1;
}

int V4l2BufferRing::queued() const {
  int n = 0;
  for (const auto q : m_queued)
    n += q;
  return n;
}

Expected<std::uint32_t> V4l2BufferRing::Dequeued(int index, std::uint32_t sequence) {
  if (index < 0 || index >= static_cast<int>(m_queued.size()))
    return MakeError(
        ErrorCode::kFailedPrecondition,
        "V4L2 returned buffer " + std::to_string(index) + " of " + std::to_string(m_queued.size()));
  if (!m_queued[static_cast<std::size_t>(index)])
    return MakeError(ErrorCode::kFailedPrecondition,
                     "V4L2 returned buffer " + std::to_string(index) + ", which was not queued");
  m_queued[static_cast<std::size_t>(index)] = 0;
  // Unsigned difference: a sequence that wraps at 2³² still counts the frames between.
  std::uint32_t gap = 0;
  if (m_have_sequence) gap = sequence - m_last_sequence - 1u;
  if (gap > 1u << 30) gap = 0;  // a sequence that went back (a restarted stream): no drop
  m_have_sequence = true;
  m_last_sequence = sequence;
  m_dropped += gap;
  return gap;
}

Status V4l2BufferRing::Queued(int index) {
  if (index < 0 || index >= static_cast<int>(m_queued.size()) ||
      m_queued[static_cast<std::size_t>(index)])
    return MakeError(ErrorCode::kFailedPrecondition,
                     "V4L2 buffer " + std::to_string(index) + " queued twice or out of range");
  m_queued[static_cast<std::size_t>(index)] = 1;
  return Status::Ok();
}

Expected<TimeUs> V4l2StampToUs(std::int64_t tv_sec, std::int64_t tv_usec, std::uint32_t flags,
                               TimeUs readout_us) {
  if ((flags & kV4l2TimestampMask) != kV4l2TimestampMonotonic)
    return MakeError(
        ErrorCode::kUnsupported, "V4L2 timestamp is not CLOCK_MONOTONIC (flags 0x" + [&] {
          char hex[16];
          std::snprintf(hex, sizeof hex, "%x", flags);
          return std::string(hex);
        }() + ")");
  // A driver's (or a hostile buffer's) seconds beyond what µs in 64 bits hold are no stamp.
  if (tv_sec < 0 || tv_usec < 0 || tv_usec >= 1'000'000 ||
      tv_sec > (std::numeric_limits<TimeUs>::max() - tv_usec) / kMicrosecondsPerSecond)
    return MakeError(ErrorCode::kParseError, "V4L2 timestamp " + std::to_string(tv_sec) + " s " +
                                                 std::to_string(tv_usec) + " µs is not valid");
  TimeUs t_us = tv_sec * kMicrosecondsPerSecond + tv_usec;
  if ((flags & kV4l2TimestampSourceMask) != kV4l2TimestampSourceSoe) t_us -= readout_us;
  return t_us;
}

}  // namespace palace::drivers
