#include "palace/drivers/v4l2_logic.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <vector>

namespace palace::drivers {
namespace {

TEST(V4l2Logic, GreyIsPreferredThenYuyvElseTheOfferedFormatsAreNamed) {
  const std::vector<std::uint32_t> uvc = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  auto a = ChooseV4l2Format(uvc);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->fourcc, V4L2_PIX_FMT_GREY);
  EXPECT_EQ(a->format, CameraPixelFormat::kMono8);
  const std::vector<std::uint32_t> colour = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV};
  auto b = ChooseV4l2Format(colour);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->format, CameraPixelFormat::kYuyv);
  const std::vector<std::uint32_t> y800 = {Fourcc('Y', '8', '0', '0')};
  EXPECT_EQ(ChooseV4l2Format(y800)->format, CameraPixelFormat::kMono8);
  const std::vector<std::uint32_t> none = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_RGB24};
  auto c = ChooseV4l2Format(none);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("MJPG, RGB3"), std::string::npos) << c.error().message;
  EXPECT_NE(ChooseV4l2Format({}).error().message.find("nothing"), std::string::npos);
  EXPECT_EQ(FourccName(0x01020304u), "????");
}

TEST(V4l2Logic, TheBufferRingCountsSequenceGapsAsDroppedFrames) {
  auto ring = V4l2BufferRing::Create(4);
  ASSERT_TRUE(ring);
  ring->QueueAll();
  EXPECT_EQ(ring->queued(), 4);
  EXPECT_EQ(*ring->Dequeued(0, 100), 0u);  // the first: no gap to count
  EXPECT_EQ(*ring->Dequeued(1, 101), 0u);
  EXPECT_EQ(*ring->Dequeued(2, 105), 3u);  // 102 .. 104 dropped by the driver
  EXPECT_EQ(ring->queued(), 1);
  EXPECT_TRUE(ring->Queued(0));
  EXPECT_EQ(*ring->Dequeued(0, 106), 0u);
  EXPECT_EQ(ring->dropped(), 3u);
  // A sequence that wraps at 2³² still counts what it skipped.
  auto wrap = V4l2BufferRing::Create(2);
  wrap->QueueAll();
  EXPECT_EQ(*wrap->Dequeued(0, 0xfffffffeu), 0u);
  EXPECT_EQ(*wrap->Dequeued(1, 1u), 2u);  // 0xffffffff and 0 skipped
}

TEST(V4l2Logic, BufferStateErrorsAreDriverBugsNamed) {
  auto ring = V4l2BufferRing::Create(2);
  ASSERT_TRUE(ring);
  EXPECT_FALSE(ring->Dequeued(0, 1));  // nothing queued yet
  ring->QueueAll();
  EXPECT_FALSE(ring->Dequeued(2, 1));  // out of range
  EXPECT_FALSE(ring->Dequeued(-1, 1));
  EXPECT_FALSE(ring->Queued(0));  // already the driver's
  EXPECT_FALSE(V4l2BufferRing::Create(0));
  EXPECT_FALSE(V4l2BufferRing::Create(33));
}

TEST(V4l2Logic, OnlyMonotonicStampsAreTakenAndEndOfFrameOnesMovedToTheStart) {
  const std::uint32_t mono_soe = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  const std::uint32_t mono_eof = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
  EXPECT_EQ(*V4l2StampToUs(12, 345678, mono_soe, 33'333), 12'345'678);
  EXPECT_EQ(*V4l2StampToUs(12, 345678, mono_eof, 33'333), 12'345'678 - 33'333);
  auto unknown = V4l2StampToUs(12, 0, V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN, 0);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("not CLOCK_MONOTONIC"), std::string::npos);
  EXPECT_FALSE(V4l2StampToUs(12, 0, V4L2_BUF_FLAG_TIMESTAMP_COPY, 0));
  EXPECT_FALSE(V4l2StampToUs(12, 1'000'000, mono_soe, 0));
  EXPECT_FALSE(V4l2StampToUs(-1, 0, mono_soe, 0));
  // Seconds whose µs overflow 64 bits (the fuzzer's find): refused, not wrapped.
  EXPECT_FALSE(V4l2StampToUs(std::int64_t{10'000'000'000'000}, 0, mono_soe, 0));
  EXPECT_TRUE(V4l2StampToUs(std::int64_t{9'000'000'000'000}, 999'999, mono_soe, 0));
}

}  // namespace
}  // namespace palace::drivers
