// The V4L2 capture's pure logic (the device I/O is v4l2_camera.hpp): the pixel format chosen
// from what the driver enumerates, the queue state of the mmap buffers with the frames the
// driver dropped, and the driver's timestamps on palace's clock. No device needed: unit-tested.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/camera_frame.hpp"

namespace palace::drivers {

// A V4L2 fourcc ('G','R','E','Y' → "GREY"); unprintable bytes as '?'.
std::string FourccName(std::uint32_t fourcc);
constexpr std::uint32_t Fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24;
}

struct V4l2FormatChoice {
  std::uint32_t fourcc = 0;
  CameraPixelFormat format = CameraPixelFormat::kUnknown;
};

// The format to capture in, from the driver's list (VIDIOC_ENUM_FMT order): 8-bit grey (GREY,
// or Y800 as some UVC cameras name it) first, since it is what palace publishes; else YUYV,
// whose Y bytes are the grey image; else refused, the offered formats named.
Expected<V4l2FormatChoice> ChooseV4l2Format(std::span<const std::uint32_t> offered);

// The queue state of N mmap buffers: each queued (the driver's) or dequeued (ours), and the
// driver's frame sequence numbers, whose gaps are frames it dropped (no buffer was queued).
class V4l2BufferRing {
 public:
  static Expected<V4l2BufferRing> Create(int n_buffers);
  // All buffers handed to the driver (after VIDIOC_REQBUFS, before STREAMON).
  void QueueAll();
  // A buffer the driver returned (VIDIOC_DQBUF) with its sequence number: the frames dropped
  // since the previous one (0 for the first), or an error for an index out of range or a
  // buffer that was not queued (a driver bug; the caller restarts the stream).
  Expected<std::uint32_t> Dequeued(int index, std::uint32_t sequence);
  // The buffer given back to the driver (VIDIOC_QBUF); an error unless it was dequeued.
  Status Queued(int index);
  int queued() const;
  bool is_queued(int index) const { return m_queued[static_cast<std::size_t>(index)] != 0; }
  std::uint64_t dropped() const { return m_dropped; }

 private:
  explicit V4l2BufferRing(int n) : m_queued(static_cast<std::size_t>(n), 0) {}
  std::vector<std::uint8_t> m_queued;
  bool m_have_sequence = false;
  std::uint32_t m_last_sequence = 0;
  std::uint64_t m_dropped = 0;
};

// The flags of a V4L2 buffer that matter to its stamp (the kernel's values, checked against
// <linux/videodev2.h> in v4l2_logic.cpp).
inline constexpr std::uint32_t kV4l2TimestampMask = 0x0000e000;
inline constexpr std::uint32_t kV4l2TimestampMonotonic = 0x00002000;
inline constexpr std::uint32_t kV4l2TimestampSourceMask = 0x00070000;
inline constexpr std::uint32_t kV4l2TimestampSourceSoe = 0x00010000;  // start of exposure

// A buffer's timestamp (struct timeval) as µs on palace's clock, at exposure start. Only
// V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC stamps are CLOCK_MONOTONIC, the clock palace uses:
// any other (unknown, copied from output) is refused. The driver stamps at the end of the
// frame unless it sets V4L2_BUF_FLAG_TSTAMP_SRC_SOE: then frame_period_us (readout) is
// subtracted to reach the exposure start (0 when unknown: the stamp is the end of frame).
Expected<TimeUs> V4l2StampToUs(std::int64_t tv_sec, std::int64_t tv_usec, std::uint32_t flags,
                               TimeUs readout_us);

}  // namespace palace::drivers
