#include "palace/core/pfm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

namespace palace {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("palace_pfm_" + name)).string();
}

TEST(Pfm, RoundTripKeepsRowsValuesNanAndInfinity) {
  const int w = 5, h = 3;
  std::vector<float> data(static_cast<std::size_t>(w * h));
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = 0.25f * static_cast<float>(i) - 1.0f;
  data[3] = std::numeric_limits<float>::quiet_NaN();
  data[7] = std::numeric_limits<float>::infinity();
  const std::string path = TempPath("grey.pfm");
  ASSERT_TRUE(WritePfm(path, data.data(), w, h, 1));
  auto image = ReadPfm(path);
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->width, w);
  EXPECT_EQ(image->height, h);
  EXPECT_EQ(image->channels, 1);
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (std::isnan(data[i]))
      EXPECT_TRUE(std::isnan(image->data[i]));
    else
      EXPECT_EQ(image->data[i], data[i]) << i;
  }
  // The file stores the bottom row first: its first float is the last row's first pixel.
  std::ifstream in(path, std::ios::binary);
  std::string magic, scale;
  int fw = 0, fh = 0;
  in >> magic >> fw >> fh >> scale;
  in.get();
  float first = 0;
  in.read(reinterpret_cast<char*>(&first), sizeof(first));
  EXPECT_EQ(magic, "Pf");
  EXPECT_EQ(scale, "-1.0");
  EXPECT_EQ(first, data[static_cast<std::size_t>((h - 1) * w)]);
  std::remove(path.c_str());
}

TEST(Pfm, ThreeChannelsAndBigEndianFiles) {
  const std::string path = TempPath("be.pfm");
  {
    std::ofstream out(path, std::ios::binary);
    out << "PF\n1 1\n1.0\n";
    const unsigned char be[12] = {0x3f, 0x80, 0, 0, 0x40, 0, 0, 0, 0xc0, 0x40, 0, 0};  // 1, 2, -3
    out.write(reinterpret_cast<const char*>(be), sizeof(be));
  }
  auto image = ReadPfm(path);
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->channels, 3);
  EXPECT_EQ(image->at(0, 0, 0), 1.0f);
  EXPECT_EQ(image->at(0, 0, 1), 2.0f);
  EXPECT_EQ(image->at(0, 0, 2), -3.0f);
  std::remove(path.c_str());
}

TEST(Pfm, BadFilesNameTheProblem) {
  const std::string path = TempPath("bad.pfm");
  auto write = [&](const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
  };
  write("P5\n2 2\n255\n");
  auto a = ReadPfm(path);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("not a PFM"), std::string::npos);
  write("Pf\n4 4\n-1.0\nabc");
  auto b = ReadPfm(path);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("truncated"), std::string::npos);
  EXPECT_NE(b.error().message.find(path), std::string::npos);
  write("Pf\n-4 4\n-1.0\n");
  EXPECT_FALSE(ReadPfm(path));
  EXPECT_FALSE(ReadPfm(TempPath("missing.pfm")));
  const float one = 1;
  EXPECT_FALSE(WritePfm(path, &one, 1, 1, 2));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace palace
