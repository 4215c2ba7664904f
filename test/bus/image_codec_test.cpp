#include "palace/bus/image_codec.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace palace::bus {
namespace {

using Msg = palace::stereo_image_pair_t;

// A 640×480 image with what JPEG meets in flight: smooth shading, hard edges (rectangles of
// different grey, like cars on asphalt) and sensor noise (σ ≈ 2 DN). `seed` varies all three.
cv::Mat SceneLike(int width, int height, unsigned seed) {
  cv::Mat image(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      image.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(60 + (r + c + seed) % 90);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, width - 40), y(0, height - 20), grey(20, 230);
  for (int i = 0; i < 30; ++i)
    cv::rectangle(image, cv::Rect(x(rng), y(rng), 36, 16), cv::Scalar(grey(rng)), cv::FILLED);
  cv::Mat noise(height, width, CV_16SC1);
  cv::randn(noise, 0, 2);
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(image, CV_8UC1);  // saturating
  return image;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

struct Pair {
  cv::Mat left = SceneLike(640, 480, 1);
  cv::Mat right = SceneLike(640, 480, 2);
};

Msg Encoded(ImageEncoding encoding, int jpeg_quality = 90) {
  const Pair p;
  Msg msg;
  const Status st = EncodeStereoPair(p.left, p.right, encoding, jpeg_quality, &msg);
  EXPECT_TRUE(st.ok()) << st.error().message;
  return msg;
}

// The error of decoding `msg`, "" when it decodes.
std::string DecodeError(const Msg& msg) {
  cv::Mat left, right;
  const Status st = DecodeStereoPair(msg, &left, &right);
  return st.ok() ? "" : st.error().message;
}

#define EXPECT_REFUSED(msg, ...)                                                      \
  do {                                                                                \
    const std::string error_ = DecodeError(msg);                                      \
    EXPECT_FALSE(error_.empty()) << "decoded, but should not have";                   \
    for (const char* part_ : {__VA_ARGS__})                                           \
      EXPECT_NE(error_.find(part_), std::string::npos) << part_ << " in: " << error_; \
  } while (false)

TEST(ImageEncodingName, ParsesEveryNameAndRefusesOthers) {
  for (const ImageEncoding e : {ImageEncoding::kGray8, ImageEncoding::kPng, ImageEncoding::kJpeg}) {
    const auto parsed = ParseImageEncoding(ImageEncodingName(e));
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(*parsed, e);
  }
  EXPECT_STREQ(ImageEncodingName(ImageEncoding::kJpeg), "jpeg");
  const auto bad = ParseImageEncoding("jpg");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("'jpg'"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(ParseImageEncoding("").has_value());
  EXPECT_FALSE(ParseImageEncoding("PNG").has_value());
}

TEST(ImageCodec, Gray8AndPngRoundTripBitExactly) {
  const Pair p;
  for (const ImageEncoding e : {ImageEncoding::kGray8, ImageEncoding::kPng}) {
    Msg msg;
    msg.utime = 1234;
    msg.seq = 7;
    ASSERT_TRUE(EncodeStereoPair(p.left, p.right, e, 90, &msg).ok()) << ImageEncodingName(e);
    EXPECT_EQ(msg.utime, 1234);  // the caller's fields stay
    EXPECT_EQ(msg.seq, 7);
    EXPECT_EQ(msg.width, 640);
    EXPECT_EQ(msg.height, 480);
    EXPECT_EQ(msg.left_size, static_cast<std::int32_t>(msg.left_data.size()));
    EXPECT_EQ(msg.right_size, static_cast<std::int32_t>(msg.right_data.size()));
    cv::Mat left, right;
    const Status st = DecodeStereoPair(msg, &left, &right);
    ASSERT_TRUE(st.ok()) << st.error().message;
    ASSERT_EQ(left.type(), CV_8UC1);
    EXPECT_EQ(MaxAbsDiff(left, p.left), 0) << ImageEncodingName(e);
    EXPECT_EQ(MaxAbsDiff(right, p.right), 0) << ImageEncodingName(e);
  }
  EXPECT_EQ(Encoded(ImageEncoding::kGray8).encoding, Msg::ENCODING_GRAY8);
  EXPECT_EQ(Encoded(ImageEncoding::kGray8).left_size, 640 * 480);
  EXPECT_EQ(Encoded(ImageEncoding::kPng).encoding, Msg::ENCODING_PNG);
}

// JPEG at quality 90 on the scene-like images: at most 24 DN off at any pixel (edges of the
// rectangles ring) and under 2 DN on average; quality 50 is worse but still a picture.
TEST(ImageCodec, JpegRoundTripsWithinItsError) {
  const Pair p;
  for (const int quality : {90, 50}) {
    Msg msg;
    ASSERT_TRUE(EncodeStereoPair(p.left, p.right, ImageEncoding::kJpeg, quality, &msg).ok());
    EXPECT_EQ(msg.encoding, Msg::ENCODING_JPEG);
    EXPECT_LT(msg.left_size, 640 * 480 / 2) << "JPEG should compress";
    cv::Mat left, right;
    const Status st = DecodeStereoPair(msg, &left, &right);
    ASSERT_TRUE(st.ok()) << st.error().message;
    const double mean_abs = cv::norm(left, p.left, cv::NORM_L1) / (640.0 * 480.0);
    std::printf("jpeg quality %d: %d bytes, max |error| %.0f DN, mean |error| %.2f DN\n", quality,
                msg.left_size, MaxAbsDiff(left, p.left), mean_abs);
    if (quality == 90) {
      EXPECT_LE(MaxAbsDiff(left, p.left), 24);
      EXPECT_LE(MaxAbsDiff(right, p.right), 24);
      EXPECT_LT(mean_abs, 2.0);
    } else {
      EXPECT_LT(mean_abs, 5.0);
    }
    EXPECT_GT(MaxAbsDiff(left, p.left), 0) << "JPEG is lossy: an exact copy means no JPEG";
  }
}

// A view into a larger image (rows not packed) encodes what it shows.
TEST(ImageCodec, EncodesAViewOfALargerImage) {
  const cv::Mat big = SceneLike(800, 600, 3);
  const cv::Mat view = big(cv::Rect(50, 40, 640, 480));
  for (const ImageEncoding e : {ImageEncoding::kGray8, ImageEncoding::kPng}) {
    Msg msg;
    ASSERT_TRUE(EncodeStereoPair(view, view, e, 90, &msg).ok());
    cv::Mat left, right;
    ASSERT_TRUE(DecodeStereoPair(msg, &left, &right).ok());
    EXPECT_EQ(MaxAbsDiff(left, view), 0) << ImageEncodingName(e);
  }
}

// Steady state: the same size into the same message reuses its vectors and decoded images.
TEST(ImageCodec, ReusesBuffersForPairsOfOneSize) {
  const Pair p;
  for (const ImageEncoding e : {ImageEncoding::kGray8, ImageEncoding::kPng}) {
    Msg msg;
    cv::Mat left, right;
    ASSERT_TRUE(EncodeStereoPair(p.left, p.right, e, 90, &msg).ok());
    ASSERT_TRUE(DecodeStereoPair(msg, &left, &right).ok());
    const std::uint8_t* data = msg.left_data.data();
    const std::uint8_t* pixels = left.data;
    ASSERT_TRUE(EncodeStereoPair(p.left, p.right, e, 90, &msg).ok());
    ASSERT_TRUE(DecodeStereoPair(msg, &left, &right).ok());
    EXPECT_EQ(msg.left_data.data(), data) << ImageEncodingName(e);
    EXPECT_EQ(left.data, pixels) << ImageEncodingName(e);
  }
}

TEST(ImageCodec, EncodeRefusesWhatIsNotAGreyPair) {
  const Pair p;
  Msg msg;
  auto error = [&](const cv::Mat& l, const cv::Mat& r, int quality = 90,
                   ImageEncoding e = ImageEncoding::kPng) {
    const Status st = EncodeStereoPair(l, r, e, quality, &msg);
    return st.ok() ? std::string() : st.error().message;
  };
  EXPECT_NE(error(cv::Mat(), p.right).find("left image is empty"), std::string::npos);
  EXPECT_NE(error(p.left, cv::Mat(480, 640, CV_8UC3)).find("right image must be CV_8UC1"),
            std::string::npos);
  EXPECT_NE(error(cv::Mat(480, 640, CV_16UC1), p.right).find("CV_8UC1"), std::string::npos);
  EXPECT_NE(error(p.left, cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))).find("one size"),
            std::string::npos);
  const cv::Mat too_wide(1, 16385, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(error(too_wide, too_wide).find("beyond palace's image limits"), std::string::npos);
  EXPECT_NE(error(p.left, p.right, 0, ImageEncoding::kJpeg).find("jpeg_quality = 0"),
            std::string::npos);
  EXPECT_NE(error(p.left, p.right, 101).find("jpeg_quality = 101"), std::string::npos);
  EXPECT_EQ(error(p.left, p.right, 1, ImageEncoding::kJpeg), "");
  EXPECT_EQ(error(p.left, p.right, 100, ImageEncoding::kJpeg), "");
}

TEST(ImageCodec, DecodeRefusesSizesThatDoNotHold) {
  Msg m = Encoded(ImageEncoding::kGray8);
  m.width = m.height = 0;
  EXPECT_REFUSED(m, "width x height = 0x0", "empty");
  m = Encoded(ImageEncoding::kGray8);
  m.height = -480;
  EXPECT_REFUSED(m, "width x height", "640x-480");
  m = Encoded(ImageEncoding::kGray8);
  m.width = m.height = 100000;  // 10 Gpx claimed by a 600 kB message
  EXPECT_REFUSED(m, "width x height", "beyond palace's image limits");
  m = Encoded(ImageEncoding::kPng);
  m.width = 16385;
  m.height = 1;
  EXPECT_REFUSED(m, "beyond palace's image limits");
  m = Encoded(ImageEncoding::kGray8);
  m.left_size = 1000;
  EXPECT_REFUSED(m, "left_size = 1000", "left_data holds 307200");
  m = Encoded(ImageEncoding::kGray8);
  m.right_size = -1;
  EXPECT_REFUSED(m, "right_size = -1", "negative");
  m = Encoded(ImageEncoding::kGray8);
  m.left_data.pop_back();  // truncated, sizes consistent
  m.left_size -= 1;
  EXPECT_REFUSED(m, "left_size = 307199", "gray8 at 640x480 needs 307200");
  m = Encoded(ImageEncoding::kGray8);
  m.width = 320;  // the data is of another size than the fields say
  EXPECT_REFUSED(m, "left_size = 307200", "needs 153600");
  m = Encoded(ImageEncoding::kGray8);
  m.right_data.resize(100);
  m.right_size = 100;
  EXPECT_REFUSED(m, "right_size = 100");
}

TEST(ImageCodec, DecodeRefusesAnUnknownEncoding) {
  Msg m = Encoded(ImageEncoding::kGray8);
  for (const int value : {3, -1, 127}) {
    m.encoding = static_cast<std::int8_t>(value);
    // Named, not a temporary: the macro's initializer list keeps only the pointer.
    const std::string expected = "encoding = " + std::to_string(value);
    EXPECT_REFUSED(m, expected.c_str(), "ENCODING_GRAY8 (0)");
  }
}

TEST(ImageCodec, DecodeRefusesBrokenPng) {
  Msg m = Encoded(ImageEncoding::kPng);
  const Msg good = m;
  m.left_data.resize(m.left_data.size() / 2);  // truncated
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data", "cut short", "IEND");

  std::mt19937 rng(5);
  m = good;
  for (auto& b : m.right_data)
    b = static_cast<std::uint8_t>(rng());  // garbage
  EXPECT_REFUSED(m, "right_data", "not a PNG stream");

  m = good;  // a valid PNG of another size than the fields say
  m.width = 320;
  m.height = 240;
  EXPECT_REFUSED(m, "left_data is a 640x480 PNG", "says 320x240");

  m = good;  // colour is not grey
  const cv::Mat colour(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imencode(".png", colour, m.left_data));
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data", "colour type 2", "8-bit grey");

  m = good;  // 16-bit grey
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000)), m.left_data));
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data", "bit depth 16");

  m = good;  // header intact, compressed data corrupted: the decoder refuses it
  for (std::size_t i = 100; i < m.left_data.size() - 100; i += 7)
    m.left_data[i] ^= 0x5A;
  EXPECT_REFUSED(m, "left_data");

  m = good;
  m.left_data.clear();
  m.left_size = 0;
  EXPECT_REFUSED(m, "left_data is not a PNG stream", "0 bytes");
}

TEST(ImageCodec, DecodeRefusesBrokenJpeg) {
  Msg m = Encoded(ImageEncoding::kJpeg);
  const Msg good = m;
  m.left_data.resize(m.left_data.size() / 2);
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data", "cut short", "end-of-image");

  std::mt19937 rng(6);
  m = good;
  for (auto& b : m.right_data)
    b = static_cast<std::uint8_t>(rng());
  EXPECT_REFUSED(m, "right_data", "not a JPEG stream");

  m = good;  // start-of-image, then garbage
  for (std::size_t i = 3; i < m.right_data.size(); ++i)
    m.right_data[i] = static_cast<std::uint8_t>(rng());
  EXPECT_REFUSED(m, "right_data");

  m = good;
  m.width = 320;
  m.height = 240;
  EXPECT_REFUSED(m, "left_data is a 640x480 JPEG", "says 320x240");

  m = good;
  const cv::Mat colour(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imencode(".jpg", colour, m.left_data));
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data", "3 component(s)");

  m = good;  // a PNG where JPEG is said
  m.left_data = Encoded(ImageEncoding::kPng).left_data;
  m.left_size = static_cast<std::int32_t>(m.left_data.size());
  EXPECT_REFUSED(m, "left_data is not a JPEG stream");
}

// Random damage anywhere in a valid message: every result is an error or two grey images of
// the stated size — never a crash, an exception or another size.
TEST(ImageCodec, SurvivesRandomlyDamagedMessages) {
  std::mt19937 rng(11);
  int refused = 0, decoded = 0;
  for (const ImageEncoding e : {ImageEncoding::kPng, ImageEncoding::kJpeg}) {
    const Msg good = Encoded(e);
    for (int trial = 0; trial < 60; ++trial) {
      Msg m = good;
      std::uniform_int_distribution<std::size_t> at(0, m.left_data.size() - 1);
      const int hits = 1 + trial % 8;
      for (int h = 0; h < hits; ++h)
        m.left_data[trial % 2 ? at(rng) % 64 : at(rng)] = static_cast<std::uint8_t>(rng());
      cv::Mat left, right;
      const Status st = DecodeStereoPair(m, &left, &right);
      if (st.ok()) {
        ++decoded;
        EXPECT_EQ(left.type(), CV_8UC1);
        EXPECT_EQ(left.size(), cv::Size(640, 480));
      } else {
        ++refused;
        EXPECT_NE(st.error().message.find("left_data"), std::string::npos) << st.error().message;
      }
    }
  }
  EXPECT_GT(refused, 0);
  std::printf("damaged messages: %d refused, %d decoded (JPEG scan damage decodes)\n", refused,
              decoded);
}

TEST(ImageCodec, DecodeRefusesNullOutputs) {
  const Msg m = Encoded(ImageEncoding::kGray8);
  cv::Mat image;
  EXPECT_FALSE(DecodeStereoPair(m, nullptr, &image).ok());
  EXPECT_FALSE(DecodeStereoPair(m, &image, nullptr).ok());
}

}  // namespace
}  // namespace palace::bus
