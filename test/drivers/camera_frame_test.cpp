#include "palace/drivers/camera_frame.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace palace::drivers {
namespace {

FrameHeader Mono8(std::int64_t w, std::int64_t h) {
  FrameHeader f;
  f.width = w;
  f.height = h;
  f.payload_bytes = w * h;
  f.format = CameraPixelFormat::kMono8;
  return f;
}

TEST(CameraFrame, APackedMono8FrameIsCopiedAsItIs) {
  std::vector<std::uint8_t> data(6 * 4);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i);
  auto layout = ValidateFrame(Mono8(6, 4), data.data(), data.size());
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_EQ(layout->stride_bytes, 6);
  std::vector<std::uint8_t> out(24);
  CopyGray8(*layout, data.data(), out.data());
  EXPECT_EQ(out, data);
}

TEST(CameraFrame, PaddedRowsMono16AndYuyvGiveTheirGreyBytes) {
  // 2 × 2 Mono16 with 2 bytes of row padding: the high (second) byte of each pixel.
  FrameHeader m16{2, 2, 6, 10, CameraPixelFormat::kMono16, FrameStatus::kComplete};
  const std::vector<std::uint8_t> d16 = {0x01, 0xa0, 0x02, 0xb0, 0, 0, 0x03, 0xc0, 0x04, 0xd0};
  auto l16 = ValidateFrame(m16, d16.data(), d16.size());
  ASSERT_TRUE(l16) << l16.error().message;
  std::vector<std::uint8_t> out(4);
  CopyGray8(*l16, d16.data(), out.data());
  EXPECT_EQ(out, (std::vector<std::uint8_t>{0xa0, 0xb0, 0xc0, 0xd0}));
  // 2 × 1 YUYV: Y0 U Y1 V.
  FrameHeader yuyv{2, 1, 0, 4, CameraPixelFormat::kYuyv, FrameStatus::kComplete};
  const std::vector<std::uint8_t> dy = {10, 128, 20, 128};
  auto ly = ValidateFrame(yuyv, dy.data(), dy.size());
  ASSERT_TRUE(ly);
  std::vector<std::uint8_t> out2(2);
  CopyGray8(*ly, dy.data(), out2.data());
  EXPECT_EQ(out2, (std::vector<std::uint8_t>{10, 20}));
}

TEST(CameraFrame, EveryBadHeaderIsRefusedByName) {
  std::vector<std::uint8_t> data(64 * 64 * 2);
  auto refused = [&](FrameHeader h, const char* word) {
    auto r = ValidateFrame(h, data.data(), data.size());
    ASSERT_FALSE(r) << word;
    EXPECT_NE(r.error().message.find(word), std::string::npos) << r.error().message;
  };
  FrameHeader h = Mono8(64, 64);
  h.status = FrameStatus::kMissingPackets;
  refused(h, "missing packets");
  refused(Mono8(0, 64), "size");
  refused(Mono8(64, -1), "size");
  refused(Mono8(20000, 1), "size");
  h = Mono8(64, 64);
  h.format = CameraPixelFormat::kUnknown;
  refused(h, "pixel format");
  h = Mono8(64, 64);
  h.stride_bytes = 63;
  refused(h, "stride");
  h = Mono8(64, 64);
  h.payload_bytes = 64 * 64 - 1;
  refused(h, "payload");
  h = Mono8(64, 64);
  h.payload_bytes = static_cast<std::int64_t>(data.size()) + 1;  // more than the buffer holds
  refused(h, "buffer");
  FrameHeader odd{3, 2, 0, 12, CameraPixelFormat::kYuyv, FrameStatus::kComplete};
  refused(odd, "odd");
  FrameHeader m16{64, 64, 65, 64 * 65, CameraPixelFormat::kMono16, FrameStatus::kComplete};
  refused(m16, "stride");  // not a whole number of 2-byte pixels
  EXPECT_FALSE(ValidateFrame(Mono8(4, 4), nullptr, 16));
}

// Random headers over a small block: whatever is accepted, CopyGray8 stays inside the block
// (run under ASan in build/asan; here it checks the arithmetic's bound directly).
TEST(CameraFrame, RandomHeadersAcceptedOnlyWhenEveryRowIsInsideTheBlock) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> data(4096);
  std::vector<std::uint8_t> out(4096 * 2);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    FrameHeader h;
    h.width = static_cast<std::int64_t>(rng() % 80) - 4;
    h.height = static_cast<std::int64_t>(rng() % 80) - 4;
    h.stride_bytes = static_cast<std::int64_t>(rng() % 200) - 8;
    h.payload_bytes = static_cast<std::int64_t>(rng() % 5000) - 8;
    h.format = static_cast<CameraPixelFormat>(rng() % 5);
    h.status = rng() % 4 == 0 ? FrameStatus::kTimeout : FrameStatus::kComplete;
    auto layout = ValidateFrame(h, data.data(), data.size());
    if (!layout) continue;
    ++accepted;
    const std::int64_t last_byte =
        layout->stride_bytes * (layout->height - 1) + layout->width * layout->bytes_per_pixel;
    ASSERT_LE(last_byte, static_cast<std::int64_t>(data.size()));
    ASSERT_LE(layout->width * layout->height, static_cast<int>(out.size()));
    CopyGray8(*layout, data.data(), out.data());
  }
  EXPECT_GT(accepted, 100);
}

}  // namespace
}  // namespace palace::drivers
