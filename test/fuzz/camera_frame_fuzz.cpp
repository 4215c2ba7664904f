// Camera frame headers (palace/drivers/camera_frame.hpp): the first 34 bytes are a frame header
// (width, height as int32; stride, payload as int64; format and status bytes, any value; 8
// bytes unused here, fuzz_seeds.cpp's layout), the rest the frame's block: ValidateFrame, and
// for a frame it accepts CopyGray8 into a buffer of exactly width × height bytes
// (AddressSanitizer catches any read outside the block).
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "palace/drivers/camera_frame.hpp"

namespace {

template <typename T>
T ReadFrameField(const std::uint8_t* p) {  // little-endian, as the fuzzer's bytes come
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::drivers;
  constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 8 + 1 + 1 + 8;
  if (size < kHeaderBytes) return 0;
  FrameHeader header;
  header.width = ReadFrameField<std::int32_t>(data);
  header.height = ReadFrameField<std::int32_t>(data + 4);
  header.stride_bytes = ReadFrameField<std::int64_t>(data + 8);
  header.payload_bytes = ReadFrameField<std::int64_t>(data + 16);
  header.format = static_cast<CameraPixelFormat>(data[24]);
  header.status = static_cast<FrameStatus>(data[25]);
  const std::uint8_t* block = data + kHeaderBytes;
  const std::size_t block_bytes = size - kHeaderBytes;
  // A copy of exactly the block's size, so that a read past it is caught.
  std::vector<std::uint8_t> owned(block, block + block_bytes);
  auto layout = ValidateFrame(header, block_bytes ? owned.data() : nullptr, block_bytes);
  if (layout) {
    PALACE_FUZZ_CHECK(layout->width == header.width && layout->height == header.height);
    std::vector<std::uint8_t> grey(static_cast<std::size_t>(layout->width) *
                                   static_cast<std::size_t>(layout->height));
    CopyGray8(*layout, owned.data(), grey.data());
  }
  (void)CameraPixelFormatName(header.format);
  (void)FrameStatusName(header.status);
  return 0;
}
