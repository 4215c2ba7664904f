// A camera frame's header checked against its bytes, before any pixel is read.
//
// Whatever the backend (Aravis's buffer, a V4L2 mmap buffer), a frame is a header — size,
// pixel format, row stride, the payload size the device reports, its status — and a block of
// bytes. The header comes from a device or a network stack and is not trusted: ValidateFrame
// is a pure function of the two (a fuzz target) that either names what is wrong or gives the
// layout that CopyGray8 may then read without going out of the block. Only what palace
// publishes is accepted: 8-bit grey (Mono8 / GREY), 16-bit grey (Mono16, the top byte kept)
// and YUYV (the Y bytes kept).
#pragma once

#include <cstddef>
#include <cstdint>

#include "palace/core/expected.hpp"

namespace palace::drivers {

enum class CameraPixelFormat : std::uint8_t { kUnknown = 0, kMono8, kMono16, kYuyv };

// "Mono8", "Mono16", "YUYV", "unknown".
const char* CameraPixelFormatName(CameraPixelFormat format);

enum class FrameStatus : std::uint8_t {
  kComplete = 0,
  kMissingPackets,  // packets lost on the way (GigE), or the driver's error flag (V4L2)
  kTimeout,         // the frame did not complete in time
  kSizeMismatch,    // the image did not fit the buffer
  kAborted,         // acquisition stopped mid-frame
  kOther,
};
const char* FrameStatusName(FrameStatus status);

// What the device says of a frame.
struct FrameHeader {
  std::int64_t width = 0, height = 0;  // pixels
  std::int64_t stride_bytes = 0;       // one row, padding included; 0: packed rows
  std::int64_t payload_bytes = 0;      // the bytes the device filled
  CameraPixelFormat format = CameraPixelFormat::kUnknown;
  FrameStatus status = FrameStatus::kComplete;
};

// A validated frame: every row of width × bytes_per_pixel lies within the payload.
struct FrameLayout {
  int width = 0, height = 0;
  std::int64_t stride_bytes = 0;
  int bytes_per_pixel = 1;
  CameraPixelFormat format = CameraPixelFormat::kUnknown;
};

inline constexpr int kMaxFrameSidePx = 16384;  // camera/image_size.hpp's limit
inline constexpr std::int64_t kMaxFramePixels = std::int64_t{1} << 26;

// Refused, each with the field named: a status other than complete (incomplete frames are
// never published); width or height not in 1 … 16384 or more than 2²⁶ pixels; an unknown
// format; a stride shorter than a row (or not a whole number of pixels); a payload shorter
// than stride × (height − 1) + one row, or longer than the block; a null block.
Expected<FrameLayout> ValidateFrame(const FrameHeader& header, const std::uint8_t* data,
                                    std::size_t data_bytes);

// Copies a validated frame to width × height packed 8-bit grey at `out` (which must hold that
// many bytes): Mono8 rows as they are, Mono16 their high byte (little-endian, as GenICam's
// Mono16), YUYV its Y bytes.
void CopyGray8(const FrameLayout& layout, const std::uint8_t* data, std::uint8_t* out);

}  // namespace palace::drivers
