#include "palace/drivers/camera_frame.hpp"

#include <cstring>
#include <string>

namespace palace::drivers {

const char* CameraPixelFormatName(CameraPixelFormat format) {
  switch (format) {
    case CameraPixelFormat::kMono8:
      return "Mono8";
    case CameraPixelFormat::kMono16:
      return "Mono16";
    case CameraPixelFormat::kYuyv:
      return "YUYV";
    case CameraPixelFormat::kUnknown:
      break;
  }
  return "unknown";
}

const char* FrameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kComplete:
      return "complete";
    case FrameStatus::kMissingPackets:
      return "missing packets";
    case FrameStatus::kTimeout:
      return "timeout";
    case FrameStatus::kSizeMismatch:
      return "size mismatch";
    case FrameStatus::kAborted:
      return "aborted";
    case FrameStatus::kOther:
      break;
  }
  return "other";
}

namespace {

Unexpected FrameError(const std::string& message) {
  return MakeError(ErrorCode::kParseError, "frame: " + message);
}

int FrameBytesPerPixel(CameraPixelFormat format) {
  switch (format) {
    case CameraPixelFormat::kMono8:
      return 1;
    case CameraPixelFormat::kMono16:
    case CameraPixelFormat::kYuyv:
      return 2;
    case CameraPixelFormat::kUnknown:
      break;
  }
  return 0;
}

}  // namespace

Expected<FrameLayout> ValidateFrame(const FrameHeader& h, const std::uint8_t* data,
                                    std::size_t data_bytes) {
  if (h.status != FrameStatus::kComplete)
    return FrameError(std::string("status ") + FrameStatusName(h.status));
  if (h.width < 1 || h.width > kMaxFrameSidePx || h.height < 1 || h.height > kMaxFrameSidePx)
    return FrameError("size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                      " is not within 1 .. " + std::to_string(kMaxFrameSidePx) + " a side");
  if (h.width * h.height > kMaxFramePixels)
    return FrameError("size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                      " is over " + std::to_string(kMaxFramePixels) + " pixels");
  const int bpp = FrameBytesPerPixel(h.format);
  if (bpp == 0) return FrameError("unknown pixel format");
  // YUYV carries two pixels in four bytes: an odd width has no whole last pair.
  if (h.format == CameraPixelFormat::kYuyv && h.width % 2 != 0)
    return FrameError("YUYV width " + std::to_string(h.width) + " is odd");
  const std::int64_t row_bytes = h.width * bpp;
  const std::int64_t stride = h.stride_bytes == 0 ? row_bytes : h.stride_bytes;
  if (stride < row_bytes || stride % bpp != 0 || stride > std::int64_t{1} << 31)
    return FrameError("stride " + std::to_string(stride) + " bytes for rows of " +
                      std::to_string(row_bytes) + " bytes");
  const std::int64_t needed = stride * (h.height - 1) + row_bytes;
  if (h.payload_bytes < needed)
    return FrameError("payload " + std::to_string(h.payload_bytes) + " bytes, " +
                      std::to_string(needed) + " needed");
  if (data == nullptr) return FrameError("no data");
  if (static_cast<std::uint64_t>(h.payload_bytes) > data_bytes)
    return FrameError("payload " + std::to_string(h.payload_bytes) + " bytes in a buffer of " +
                      std::to_string(data_bytes));
  return FrameLayout{static_cast<int>(h.width), static_cast<int>(h.height), stride, bpp, h.format};
}

void CopyGray8(const FrameLayout& layout, const std::uint8_t* data, std::uint8_t* out) {
  const auto w = static_cast<std::size_t>(layout.width);
  for (int y = 0; y < layout.height; ++y) {
    const std::uint8_t* row = data + layout.stride_bytes * y;
    std::uint8_t* dst = out + w * static_cast<std::size_t>(y);
    if (layout.format == CameraPixelFormat::kMono8) {
      std::memcpy(dst, row, w);
    } else {
      // Mono16 little-endian: the high byte is the second; YUYV: Y is the first of each two.
      const std::size_t pick = layout.format == CameraPixelFormat::kMono16 ? 1 : 0;
      for (std::size_t x = 0; x < w; ++x)
        dst[x] = row[2 * x + pick];
    }
  }
}

}  // namespace palace::drivers
