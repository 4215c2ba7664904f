#include "palace/stereo/disparity_matcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "palace/stereo/prefilter.hpp"
#include "stereo/matching_kernels.hpp"

namespace palace::stereo {
namespace {

// A textured right image and the left image it would see shifted by `disparity` pixels
// (left x ↔ right x − d), with a flat (untextured) square in the middle.
void ShiftedPair(double disparity, cv::Mat* left, cv::Mat* right) {
  cv::Mat noise(240, 320, CV_8UC1);
  cv::theRNG().state = 42;
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, *right, cv::Size(), 1.2);
  cv::Mat map_x(240, 320, CV_32FC1), map_y(240, 320, CV_32FC1);
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      map_x.at<float>(y, x) = static_cast<float>(x - disparity);
      map_y.at<float>(y, x) = static_cast<float>(y);
    }
  cv::remap(*right, *left, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  (*left)(cv::Rect(200, 100, 40, 40)).setTo(120);
  (*right)(cv::Rect(200 - static_cast<int>(disparity), 100, 40, 40)).setTo(120);
}

// ShiftedPair at 17.6 px with a nearer band (rows 60–89) at 31.2 px, so that paths cross
// disparity jumps; raw and prefiltered.
void TwoSurfacePair(cv::Mat* left, cv::Mat* right, cv::Mat* fl, cv::Mat* fr) {
  ShiftedPair(17.6, left, right);
  cv::Mat band_l, band_r;
  ShiftedPair(31.2, &band_l, &band_r);
  band_l.rowRange(60, 90).copyTo(left->rowRange(60, 90));
  band_r.rowRange(60, 90).copyTo(right->rowRange(60, 90));
  ASSERT_TRUE(Prefilter(*left, PrefilterOptions{}, fl));
  ASSERT_TRUE(Prefilter(*right, PrefilterOptions{}, fr));
}

struct Mode {
  MatchMode mode;
  MatchCost cost;
  int window;
  int threads;
  int paths = 5;
};

void PrintTo(const Mode& m, std::ostream* os) {
  *os << (m.mode == MatchMode::kBlock ? "block" : "sgm") << "_"
      << (m.cost == MatchCost::kSad ? "sad" : "census") << "_w" << m.window << "_t" << m.threads
      << "_p" << m.paths;
}

class Matching : public ::testing::TestWithParam<Mode> {};

TEST_P(Matching, FindsASubPixelShiftAndLeavesFlatAreasAsHoles) {
  cv::Mat left, right;
  ShiftedPair(12.3, &left, &right);
  cv::Mat fl, fr;
  ASSERT_TRUE(Prefilter(left, PrefilterOptions{}, &fl));
  ASSERT_TRUE(Prefilter(right, PrefilterOptions{}, &fr));
  {
    const int threads = GetParam().threads;
    MatchOptions o;
    o.max_disparity = 32;
    o.threads = threads;
    o.mode = GetParam().mode;
    o.cost = GetParam().cost;
    o.window_px = GetParam().window;
    o.paths = GetParam().paths;
    o.texture_threshold = 4;
    auto matcher = DisparityMatcher::Create(o);
    ASSERT_TRUE(matcher);
    cv::Mat disparity;
    ASSERT_TRUE(matcher->Compute(fl, fr, &disparity, &left, &right));
    double sum = 0, worst = 0;
    int valid = 0, interior = 0, flat_valid = 0;
    for (int y = 10; y < 230; ++y) {
      for (int x = 50; x < 310; ++x) {
        const bool flat = x >= 206 && x < 234 && y >= 106 && y < 134;
        const double d = static_cast<double>(disparity.at<float>(y, x));
        if (flat) {
          flat_valid += std::isnan(d) ? 0 : 1;
          continue;
        }
        if (x >= 190 && x < 250 && y >= 90 && y < 150) continue;  // the flat square's edges
        ++interior;
        if (std::isnan(d)) continue;
        ++valid;
        sum += d - 12.3;
        worst = std::max(worst, std::abs(d - 12.3));
      }
    }
    EXPECT_GT(valid, 0.95 * interior) << threads;
    // Mean bias at a 0.3 px fraction: block matching's equiangular fit has next to none; the
    // semi-global sum pulls fractions towards whole pixels (measured 0.07 px census, 0.10 px
    // SAD; the known limit of fitting the smoothed cost, docs/stereo.md).
    const double bias_limit = GetParam().mode == MatchMode::kBlock ? 0.05 : 0.12;
    EXPECT_LT(std::abs(sum / valid), bias_limit) << threads;
    EXPECT_LT(worst, 0.5) << threads;
    EXPECT_EQ(flat_valid, 0) << threads;  // untextured: holes, never guesses
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, Matching,
    ::testing::Values(Mode{MatchMode::kBlock, MatchCost::kSad, 9, 1},
                      Mode{MatchMode::kBlock, MatchCost::kSad, 9, 2},
                      Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 1},
                      Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 2},
                      Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 1, 3},
                      Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 2, 3},
                      Mode{MatchMode::kSemiGlobal, MatchCost::kSad, 5, 1},
                      Mode{MatchMode::kBlock, MatchCost::kCensus, 5, 1}));

// The AVX-512, AVX2 and baseline builds of the kernels must agree to the bit (those this CPU can
// run; SetIsa refuses the others).
TEST(DisparityMatcher, EveryInstructionSetGivesTheSameDisparities) {
  cv::Mat left, right, fl, fr;
  ASSERT_NO_FATAL_FAILURE(TwoSurfacePair(&left, &right, &fl, &fr));
  const detail::Isa widest = detail::ActiveIsa();
  int compared = 0;
  for (const Mode& m : {Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 1},
                        Mode{MatchMode::kSemiGlobal, MatchCost::kSad, 7, 2},
                        Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 1, 3},
                        Mode{MatchMode::kSemiGlobal, MatchCost::kCensus, 5, 1, 5},
                        Mode{MatchMode::kBlock, MatchCost::kSad, 9, 1},
                        Mode{MatchMode::kBlock, MatchCost::kCensus, 5, 1}}) {
    MatchOptions o;
    o.max_disparity = 48;
    o.mode = m.mode;
    o.cost = m.cost;
    o.window_px = m.window;
    o.threads = m.threads;
    o.paths = m.paths;
    cv::Mat reference;
    for (detail::Isa isa : {detail::Isa::kAvx512, detail::Isa::kAvx2, detail::Isa::kBaseline}) {
      if (!detail::SetIsa(isa)) continue;
      auto matcher = DisparityMatcher::Create(o);
      ASSERT_TRUE(matcher);
      cv::Mat d;
      ASSERT_TRUE(matcher->Compute(fl, fr, &d, &left, &right));
      if (reference.empty()) {
        reference = d;
        EXPECT_GT(cv::countNonZero(d == d), d.total() / 2);  // NaN ≠ NaN: counts valid pixels
        continue;
      }
      ++compared;
      EXPECT_EQ(0, std::memcmp(reference.data, d.data, d.total() * d.elemSize()))
          << detail::IsaName(isa);
    }
  }
  ASSERT_TRUE(detail::SetIsa(widest));
  // On an x86-64 CPU at least the baseline is compared with what the CPU runs best.
  if (widest != detail::Isa::kBaseline) {
    EXPECT_GE(compared, 6);
  }
}

// Three paths leave out the diagonals: on a pair with a disparity jump the two sums differ
// somewhere (else the option would not reach the kernel), and both range the surfaces.
TEST(DisparityMatcher, ThreePathsDropTheDiagonals) {
  cv::Mat left, right, fl, fr;
  ASSERT_NO_FATAL_FAILURE(TwoSurfacePair(&left, &right, &fl, &fr));
  cv::Mat d[2];
  for (int i = 0; i < 2; ++i) {
    MatchOptions o;
    o.max_disparity = 48;
    o.paths = i == 0 ? 5 : 3;
    auto matcher = DisparityMatcher::Create(o);
    ASSERT_TRUE(matcher);
    ASSERT_TRUE(matcher->Compute(fl, fr, &d[i], &left, &right));
    for (const auto& [y, truth] : {std::pair{40, 17.6}, std::pair{75, 31.2}}) {
      int close = 0;
      for (int x = 60; x < 180; ++x)
        close += std::abs(static_cast<double>(d[i].at<float>(y, x)) - truth) < 0.5 ? 1 : 0;
      EXPECT_GT(close, 110) << o.paths << " paths, row " << y;
    }
  }
  EXPECT_NE(0, std::memcmp(d[0].data, d[1].data, d[0].total() * d[0].elemSize()));
}

TEST(DisparityMatcher, CensusNeedsTheRawImages) {
  auto m = DisparityMatcher::Create(MatchOptions{});  // default: semi-global census
  ASSERT_TRUE(m);
  cv::Mat d, image(64, 64, CV_8UC1, cv::Scalar(9));
  auto missing = m->Compute(image, image, &d);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("raw"), std::string::npos);
}

TEST(DisparityMatcher, RefusesBadOptionsAndInputs) {
  MatchOptions o;
  o.max_disparity = 100;
  auto a = DisparityMatcher::Create(o);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("multiple of 16"), std::string::npos);
  o = MatchOptions{};
  o.window_px = 8;
  EXPECT_FALSE(DisparityMatcher::Create(o));
  o = MatchOptions{};
  o.paths = 4;
  auto paths = DisparityMatcher::Create(o);
  ASSERT_FALSE(paths);
  EXPECT_NE(paths.error().message.find("paths must be 3 or 5, got 4"), std::string::npos);
  auto m = DisparityMatcher::Create(MatchOptions{});
  ASSERT_TRUE(m);
  cv::Mat d;
  EXPECT_FALSE(m->Compute(cv::Mat(), cv::Mat(), &d));
  auto size = m->Compute(cv::Mat(100, 100, CV_8UC1), cv::Mat(100, 90, CV_8UC1), &d);
  ASSERT_FALSE(size);
  EXPECT_NE(size.error().message.find("100x100"), std::string::npos);
  EXPECT_FALSE(m->Compute(cv::Mat(100, 100, CV_32FC1), cv::Mat(100, 100, CV_32FC1), &d));
}

}  // namespace
}  // namespace palace::stereo
