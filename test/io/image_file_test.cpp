// The bounded image reader: lying headers, truncated rasters and files that are not images
// end in an error naming the file, before anything is decoded.
#include "palace/io/image_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace palace::io {
namespace {

namespace fs = std::filesystem;

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("palace_io_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string Path(const std::string& name) const { return (m_dir / name).string(); }
  void WriteBytes(const std::string& name, const std::string& bytes) const {
    std::ofstream(m_dir / name, std::ios::binary) << bytes;
  }
  // A real image of w × h with a gradient, written by OpenCV.
  std::string WriteReal(const std::string& name, int w, int h, int type = CV_8UC1) const {
    cv::Mat m(h, w, type);
    cv::randu(m, 0, 255);
    EXPECT_TRUE(cv::imwrite(Path(name), m));
    return Path(name);
  }
  // The first `keep` bytes of a file.
  void Truncate(const std::string& path, std::uintmax_t keep) const { fs::resize_file(path, keep); }
  fs::path m_dir;
};

std::string PngHeader(std::uint32_t w, std::uint32_t h) {
  std::string b = "\x89PNG\r\n\x1a\n";
  b += std::string("\0\0\0\x0d", 4) + "IHDR";
  for (std::uint32_t v : {w, h})
    for (int s = 24; s >= 0; s -= 8)
      b += static_cast<char>((v >> s) & 0xFF);
  b += std::string("\x08\x00\x00\x00\x00", 5) + std::string(4, '\0');  // depth 8, grey; CRC
  return b;
}

TEST_F(ImageFileTest, ReadsTheSizeOfEveryFormatFromItsHeader) {
  for (const char* name : {"a.png", "a.jpg", "a.pgm", "a.bmp", "a.tiff"}) {
    const std::string path = WriteReal(name, 37, 23);
    auto header = ReadImageHeader(path);
    ASSERT_TRUE(header) << header.error().message;
    EXPECT_EQ(header->width_px, 37) << name;
    EXPECT_EQ(header->height_px, 23) << name;
    auto image = ReadImage(path, ImageColour::kGrey);
    ASSERT_TRUE(image) << image.error().message;
    EXPECT_EQ(image->size(), cv::Size(37, 23)) << name;
  }
  const std::string colour = WriteReal("c.ppm", 12, 9, CV_8UC3);
  auto header = ReadImageHeader(colour);
  ASSERT_TRUE(header);
  EXPECT_EQ(header->channels, 3);
  auto image = ReadImage(colour);
  ASSERT_TRUE(image);
  EXPECT_EQ(image->channels(), 3);
}

TEST_F(ImageFileTest, ALyingHeaderIsRefusedBeforeAnythingIsAllocated) {
  WriteBytes("huge.png", PngHeader(100000, 100000));
  auto image = ReadImage(Path("huge.png"));
  ASSERT_FALSE(image);
  EXPECT_NE(image.error().message.find("huge.png (png header): size 100000x100000 is beyond"),
            std::string::npos)
      << image.error().message;
  // Within the side limit, over the pixel limit.
  WriteBytes("wide.png", PngHeader(16000, 16000));
  EXPECT_FALSE(ReadImageHeader(Path("wide.png")));
  // A zero size.
  WriteBytes("zero.png", PngHeader(0, 10));
  auto zero = ReadImageHeader(Path("zero.png"));
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message.find("is empty"), std::string::npos);
  // Limits of the caller's own.
  const std::string small = WriteReal("small.png", 200, 10);
  EXPECT_TRUE(ReadImage(small));
  EXPECT_FALSE(ReadImage(small, ImageColour::kUnchanged, ImageLimits{100, 5000}));
  EXPECT_FALSE(CheckImageSize("m", 4, 1LL << 40));
  EXPECT_TRUE(CheckImageSize("m", 640, 480));
}

TEST_F(ImageFileTest, TruncatedRastersAreRefusedNotReturnedHalfGrey) {
  for (const char* name : {"t.png", "t.jpg", "t.pgm", "t.bmp"}) {
    const std::string path = WriteReal(name, 64, 48);
    Truncate(path, fs::file_size(path) / 2);
    auto image = ReadImage(path);
    ASSERT_FALSE(image) << name << " was read";
    EXPECT_NE(image.error().message.find(path), std::string::npos) << image.error().message;
  }
  const std::string pgm = Path("t.pgm");
  EXPECT_NE(ReadImage(pgm).error().message.find("is cut short"), std::string::npos);
  const std::string jpg = Path("t.jpg");
  EXPECT_NE(ReadImage(jpg).error().message.find("no end marker"), std::string::npos);
}

TEST_F(ImageFileTest, WhatIsNotAnImageIsNamed) {
  WriteBytes("text.png", "this is not a PNG");
  WriteBytes("empty.png", "");
  fs::create_directories(m_dir / "folder.png");
  const std::pair<const char*, const char*> cases[] = {
      {"text.png", "not an image palace reads"},
      {"empty.png", "is empty (0 bytes)"},
      {"folder.png", "is a directory"},
      {"absent.png", "no such file"},
  };
  for (const auto& [name, what] : cases) {
    auto image = ReadImage(Path(name));
    ASSERT_FALSE(image) << name;
    EXPECT_EQ(image.error().message.rfind(Path(name) + ": ", 0), 0u) << image.error().message;
    EXPECT_NE(image.error().message.find(what), std::string::npos) << image.error().message;
  }
  // A PNG signature with its header cut off.
  WriteBytes("short.png", PngHeader(10, 10).substr(0, 14));
  EXPECT_NE(ReadImage(Path("short.png")).error().message.find("cut short"), std::string::npos);
}

TEST_F(ImageFileTest, WriteErrorsNameThePath) {
  const cv::Mat m(4, 4, CV_8UC1, cv::Scalar(9));
  EXPECT_TRUE(WriteImage(Path("ok.png"), m));
  const Status missing = WriteImage(Path("no/such/folder/x.png"), m);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no/such/folder/x.png"), std::string::npos);
  const Status extension = WriteImage(Path("x.unknown"), m);
  ASSERT_FALSE(extension);
  EXPECT_NE(extension.error().message.find("x.unknown"), std::string::npos);
}

}  // namespace
}  // namespace palace::io
