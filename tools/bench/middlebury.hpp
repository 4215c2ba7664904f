// The Middlebury pairs of ../shared/data/stereo with their ground truth, the accuracy scores
// the stereo requirements use (bad-1, bad-2 of estimates, bad-2 with holes as errors, density;
// docs/stereo.md, "Accuracy on Middlebury"), and OpenCV's StereoBM and StereoSGBM at the
// settings those requirements compare against: shared by palace_bench_stereo and the
// shared-data accuracy test, so both measure the same thing.
#pragma once

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../cv_pfm.hpp"

namespace palace::bench {

struct Pair {
  std::string name, left, right, truth;
  double scale;      // 8-bit truth: d = value / scale; 0 for the float PFM
  std::string mask;  // optional: 255 = evaluate
};

inline const std::vector<Pair> kPairs = {
    {"tsukuba", "tsukuba/tsukuba_l.png", "tsukuba/tsukuba_r.png", "tsukuba/groundtruth.png", 16,
     "tsukuba/nonocc.png"},
    {"cones", "cones/im2.png", "cones/im6.png", "cones/disp2.png", 4, ""},
    {"teddy", "teddy/im2.png", "teddy/im6.png", "teddy/disp2.pgm", 4, ""},
    {"Cloth3", "Cloth3/view1.png", "Cloth3/view5.png", "Cloth3/disp1.png", 2, ""},
    {"Motorcycle", "Motorcycle/motorcycle_left.png", "Motorcycle/motorcycle_right.png",
     "Motorcycle/disp0GT_derived.pfm", 0, ""},
};

// Ground truth as CV_32F with NaN where unknown (or masked out).
inline cv::Mat LoadTruth(const std::string& dir, const Pair& p) {
  cv::Mat truth;
  if (p.scale == 0) {
    auto image = tools::ReadPfmImage(dir + "/" + p.truth);
    if (!image || image->channels() != 1) return {};
    truth = *image;
    truth.setTo(std::numeric_limits<float>::quiet_NaN(),
                truth == std::numeric_limits<float>::infinity());
  } else {
    cv::Mat raw = cv::imread(dir + "/" + p.truth, cv::IMREAD_GRAYSCALE);
    if (raw.empty()) return {};
    raw.convertTo(truth, CV_32F, 1.0 / p.scale);
    truth.setTo(std::numeric_limits<float>::quiet_NaN(), raw == 0);
  }
  if (!p.mask.empty()) {
    cv::Mat mask = cv::imread(dir + "/" + p.mask, cv::IMREAD_GRAYSCALE);
    truth.setTo(std::numeric_limits<float>::quiet_NaN(), mask != 255);
  }
  return truth;
}

struct Scores {
  double density = 0, bad1 = 0, bad2 = 0, bad2_all = 0;
};

inline Scores Score(const cv::Mat& disparity, const cv::Mat& truth) {
  double known = 0, estimated = 0, bad1 = 0, bad2 = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const float t = truth.at<float>(y, x);
      if (std::isnan(t)) continue;
      ++known;
      const float d = disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      ++estimated;
      const float e = std::abs(d - t);
      bad1 += e > 1.0f ? 1 : 0;
      bad2 += e > 2.0f ? 1 : 0;
    }
  }
  Scores s;
  s.density = known > 0 ? estimated / known : 0;
  s.bad1 = estimated > 0 ? bad1 / estimated : 0;
  s.bad2 = estimated > 0 ? bad2 / estimated : 0;
  s.bad2_all = known > 0 ? (bad2 + known - estimated) / known : 0;
  return s;
}

// OpenCV's fixed-point disparity (× 16, invalid < 0) as float with NaN.
inline cv::Mat FromOpenCv(const cv::Mat& fixed) {
  cv::Mat out;
  fixed.convertTo(out, CV_32F, 1.0 / 16);
  out.setTo(std::numeric_limits<float>::quiet_NaN(), fixed < 0);
  return out;
}

inline cv::Mat RunBm(const cv::Mat& l, const cv::Mat& r, int D) {
  auto bm = cv::StereoBM::create(D, 9);
  bm->setUniquenessRatio(10);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(2);
  cv::Mat d;
  bm->compute(l, r, d);
  return FromOpenCv(d);
}

inline cv::Mat RunSgbm(const cv::Mat& l, const cv::Mat& r, int D) {
  auto sgbm =
      cv::StereoSGBM::create(0, D, 5, 200, 800, 1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat d;
  sgbm->compute(l, r, d);
  return FromOpenCv(d);
}

// The disparity range a pair needs: its ground truth's maximum, rounded up to 16.
inline int DisparityRange(const cv::Mat& truth) {
  double max_d = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x)
      if (!std::isnan(truth.at<float>(y, x)))
        max_d = std::max(max_d, static_cast<double>(truth.at<float>(y, x)));
  return std::max(16, static_cast<int>(std::ceil((max_d + 1) / 16.0)) * 16);
}

}  // namespace palace::bench
