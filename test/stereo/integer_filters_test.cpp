// palace's own 8-bit Gaussian, pyrDown and remap table against OpenCV's: the same pixels, bit for
// bit, on random images and maps, the borders and odd sizes included.
#include "palace/stereo/integer_filters.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "palace/sim/stereo_rig.hpp"
#include "palace/stereo/rectification.hpp"
#include "palace/stereo/remap_table.hpp"

namespace palace::stereo {
namespace {

cv::Mat RandomImage(cv::Size size, unsigned seed) {
  cv::Mat image(size, CV_8UC1);
  cv::theRNG().state = seed;
  cv::randu(image, 0, 256);
  return image;
}

// The pixels differing between two 8-bit images of one size (-1 when the sizes differ).
int Differences(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

const cv::Size kSizes[] = {{640, 480}, {37, 23}, {5, 3}, {1, 1}, {2, 9}, {9, 2}};

TEST(GaussianBlur8u, MatchesOpenCvBitForBit) {
  for (const double sigma : {0.3, 0.45, 0.7, 1.0, 1.37, 2.0, 3.3, 5.0}) {
    GaussianBlur8u blur(sigma);
    int sum = 0;
    for (int t : blur.taps())
      sum += t;
    EXPECT_EQ(sum, 256) << "sigma " << sigma;
    unsigned seed = 1;
    for (const cv::Size size : kSizes) {
      const cv::Mat image = RandomImage(size, seed++);
      cv::Mat ours, theirs;
      blur.Apply(image, &ours);
      cv::GaussianBlur(image, theirs, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
      EXPECT_EQ(Differences(ours, theirs), 0) << "sigma " << sigma << ", " << size;
    }
  }
}

TEST(GaussianBlur8u, ExtremesAndAKeptBuffer) {
  // 0/255 stripes: the largest sums; the same object on images of other sizes, one a region of a
  // larger image, which is filtered as a whole image (OpenCV's BORDER_ISOLATED; without it
  // OpenCV reads the pixels around the region).
  cv::Mat stripes(48, 64, CV_8UC1);
  for (int y = 0; y < stripes.rows; ++y)
    for (int x = 0; x < stripes.cols; ++x)
      stripes.at<std::uint8_t>(y, x) = ((x / 3 + y / 2) % 2) ? 255 : 0;
  GaussianBlur8u blur(1.0);
  cv::Mat ours, theirs;
  for (const cv::Mat& image : {stripes, cv::Mat(stripes, cv::Rect(3, 5, 40, 30)),
                               cv::Mat(480, 640, CV_8UC1, cv::Scalar(255))}) {
    blur.Apply(image, &ours);
    cv::GaussianBlur(image, theirs, cv::Size(), 1.0, 1.0,
                     cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    EXPECT_EQ(Differences(ours, theirs), 0) << image.size();
  }
}

TEST(PyrDown8u, MatchesOpenCvBitForBit) {
  std::vector<std::uint16_t> rows;
  unsigned seed = 11;
  for (const cv::Size size :
       {cv::Size(640, 480), cv::Size(320, 240), cv::Size(37, 23), cv::Size(1, 1), cv::Size(2, 2),
        cv::Size(3, 5), cv::Size(6, 1), cv::Size(4, 7)}) {
    const cv::Mat image = RandomImage(size, seed++);
    cv::Mat ours, theirs;
    PyrDown8u(image, &ours, &rows);
    cv::pyrDown(image, theirs);
    EXPECT_EQ(Differences(ours, theirs), 0) << size;
  }
  // A region of a larger image: its own borders, as OpenCV's.
  const cv::Mat big = RandomImage({90, 70}, 3);
  const cv::Mat region(big, cv::Rect(5, 9, 61, 43));
  cv::Mat ours, theirs;
  PyrDown8u(region, &ours, &rows);
  cv::pyrDown(region, theirs);
  EXPECT_EQ(Differences(ours, theirs), 0);
}

cv::Mat Remapped(const cv::Mat& image, const cv::Mat& map_x, const cv::Mat& map_y) {
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

// Pixels of `ours` that differ from OpenCV's remap, apart from (0, 0), whose map x is NaN: that
// output is the border value (0) on every CPU. (OpenCV converts the NaN as the CPU does, to
// INT_MIN on x86-64, outside the image, but to 0 on aarch64, where it samples column 0.)
int DifferencesFromOpenCv(const cv::Mat& ours, const cv::Mat& image, const cv::Mat& map_x,
                          const cv::Mat& map_y) {
  EXPECT_EQ(ours.at<std::uint8_t>(0, 0), 0) << "a NaN map entry is outside the source";
  cv::Mat theirs = Remapped(image, map_x, map_y);
  theirs.at<std::uint8_t>(0, 0) = ours.at<std::uint8_t>(0, 0);
  return Differences(ours, theirs);
}

TEST(RemapTable, MatchesOpenCvOnRandomMaps) {
  // Maps over and beyond the source, on 1/64-pixel steps (where the 1/32 rounding ties) and
  // off them, with NaN and far-away entries.
  std::mt19937 rng(5);
  const cv::Size source(53, 31), output(47, 29);
  std::uniform_real_distribution<float> ux(-3, 56), uy(-3, 34);
  for (const bool ties : {false, true}) {
    cv::Mat map_x(output, CV_32FC1), map_y(output, CV_32FC1);
    for (int y = 0; y < output.height; ++y)
      for (int x = 0; x < output.width; ++x) {
        float fx = ux(rng), fy = uy(rng);
        if (ties) {
          fx = std::round(fx * 64) / 64;
          fy = std::round(fy * 64) / 64;
        }
        map_x.at<float>(y, x) = fx;
        map_y.at<float>(y, x) = fy;
      }
    map_x.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
    map_x.at<float>(0, 1) = -1e6f;
    map_y.at<float>(0, 2) = 1e9f;
    map_x.at<float>(0, 3) = -1.0f;  // only the right-hand taps inside
    map_y.at<float>(0, 4) = 30.5f;  // only the upper taps inside
    auto table = RemapTable::Create(map_x, map_y, source);
    ASSERT_TRUE(table);
    const cv::Mat image = RandomImage(source, ties ? 3 : 4);
    cv::Mat ours;
    ASSERT_TRUE(table->Apply(image, &ours));
    EXPECT_EQ(DifferencesFromOpenCv(ours, image, map_x, map_y), 0) << "ties " << ties;
    // A source with a row step of its own (a region of a larger image).
    const cv::Mat big = RandomImage({80, 40}, 9);
    const cv::Mat region(big, cv::Rect(7, 4, source.width, source.height));
    cv::Mat a;
    ASSERT_TRUE(table->Apply(region, &a));
    EXPECT_EQ(DifferencesFromOpenCv(a, region, map_x, map_y), 0);
  }
}

TEST(RemapTable, MatchesOpenCvOnTheRigsRectification) {
  const auto rig = sim::DefaultStereoRig();
  auto pair = Rectify(rig.left, rig.right);
  ASSERT_TRUE(pair);
  const cv::Size source(rig.left.size().width_px, rig.left.size().height_px);
  auto table = RemapTable::Create(pair->left_map_x, pair->left_map_y, source);
  ASSERT_TRUE(table);
  const cv::Mat image = RandomImage(source, 21);
  cv::Mat ours;
  ASSERT_TRUE(table->Apply(image, &ours));
  EXPECT_EQ(Differences(ours, Remapped(image, pair->left_map_x, pair->left_map_y)), 0);
}

TEST(RemapTable, RefusesWhatItCannotResample) {
  cv::Mat map(4, 4, CV_32FC1, cv::Scalar(1));
  EXPECT_FALSE(RemapTable::Create(map, cv::Mat(4, 5, CV_32FC1), {8, 8}));
  EXPECT_FALSE(RemapTable::Create(map, cv::Mat(4, 4, CV_64FC1), {8, 8}));
  EXPECT_FALSE(RemapTable::Create(map, map, {1, 8}));
  auto table = RemapTable::Create(map, map, {8, 8});
  ASSERT_TRUE(table);
  cv::Mat out;
  const auto wrong_size = table->Apply(cv::Mat(8, 9, CV_8UC1, cv::Scalar(0)), &out);
  ASSERT_FALSE(wrong_size);
  EXPECT_NE(wrong_size.error().message.find("8x8"), std::string::npos)
      << wrong_size.error().message;
  EXPECT_FALSE(table->Apply(cv::Mat(8, 8, CV_8UC3), &out));
  EXPECT_FALSE(RemapTable().Apply(cv::Mat(8, 8, CV_8UC1), &out));
}

}  // namespace
}  // namespace palace::stereo
