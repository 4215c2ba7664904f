// The stereo accuracy requirements (docs/stereo.md, "Accuracy on Middlebury") on the Middlebury
// pairs of ../shared/data/stereo, with OpenCV's StereoBM and StereoSGBM run on the same images
// in the same test: palace's bad-2 among its estimates ≤ StereoBM's, and its bad-2 with holes
// as errors ≤ StereoSGBM's (means over the set).
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core/utility.hpp>

#include "bench/middlebury.hpp"
#include "palace/stereo/disparity_pipeline.hpp"

namespace palace::stereo {
namespace {

TEST(SharedDataMiddlebury, SgbmCoverageAtStereoBmErrorRate) {
  cv::setNumThreads(1);
  const std::string dir = PALACE_SHARED_DATA_DIR "/stereo";
  bench::Scores ours, bm, sgbm;
  int pairs = 0;
  for (const bench::Pair& p : bench::kPairs) {
    const cv::Mat l = cv::imread(dir + "/" + p.left, cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "/" + p.right, cv::IMREAD_GRAYSCALE);
    const cv::Mat truth = bench::LoadTruth(dir, p);
    ASSERT_FALSE(l.empty() || r.empty() || truth.empty()) << p.name;
    const int D = bench::DisparityRange(truth);
    DisparityOptions o;
    o.match.max_disparity = D;
    auto matcher = RectifiedDisparity::Create(o);
    ASSERT_TRUE(matcher);
    cv::Mat d;
    ASSERT_TRUE(matcher->Compute(l, r, &d));
    const bench::Scores s = bench::Score(d, truth), b = bench::Score(bench::RunBm(l, r, D), truth),
                        g = bench::Score(bench::RunSgbm(l, r, D), truth);
    std::printf("%-11s palace %5.1f%% dense, bad-2 %.2f%%, all %.2f%% | BM %.2f%% | SGBM %.2f%%\n",
                p.name.c_str(), 100 * s.density, 100 * s.bad2, 100 * s.bad2_all, 100 * b.bad2,
                100 * g.bad2_all);
    for (auto [sum, one] : {std::pair{&ours, &s}, std::pair{&bm, &b}, std::pair{&sgbm, &g}}) {
      sum->density += one->density / 5;
      sum->bad2 += one->bad2 / 5;
      sum->bad2_all += one->bad2_all / 5;
    }
    ++pairs;
  }
  ASSERT_EQ(pairs, 5);
  std::printf(
      "mean: palace bad-2 %.2f%% (StereoBM %.2f%%), holes as errors %.2f%% (StereoSGBM "
      "%.2f%%)\n",
      100 * ours.bad2, 100 * bm.bad2, 100 * ours.bad2_all, 100 * sgbm.bad2_all);
  EXPECT_LE(ours.bad2, bm.bad2);
  EXPECT_LE(ours.bad2_all, sgbm.bad2_all);
}

}  // namespace
}  // namespace palace::stereo
