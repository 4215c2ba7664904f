// Disparity of an already rectified pair: prefilter both images, then block matching
// (thesis §2.1.2 steps two and four). What `palace_stereo --rectified` runs on Middlebury-style
// pairs, and the core of the full pipeline.
#pragma once

#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"
#include "palace/stereo/disparity_matcher.hpp"
#include "palace/stereo/prefilter.hpp"
#include "palace/stereo/subpixel_refinement.hpp"

namespace palace::stereo {

struct DisparityOptions {
  PrefilterOptions prefilter;
  MatchOptions match;
  RefineOptions refine;
};

// Milliseconds per stage of one Compute (0 for stages that did not run).
struct StageTimes {
  double pyramid_ms = 0, prefilter_ms = 0, rectify_ms = 0, disparity_ms = 0, refine_ms = 0;
  double range_ms = 0;
  double total_ms = 0;
};

class RectifiedDisparity {
 public:
  static Expected<RectifiedDisparity> Create(const DisparityOptions& options);
  // left, right: 8-bit grey, same size. disparity: CV_32FC1, NaN where invalid. refine: what
  // the sub-pixel refinement measured (empty when it did not run).
  Status Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity,
                 StageTimes* times = nullptr, RefineStats* refine = nullptr);

 private:
  explicit RectifiedDisparity(DisparityMatcher matcher) : m_matcher(std::move(matcher)) {}
  DisparityOptions m_options;
  DisparityMatcher m_matcher;
  cv::Mat m_left, m_right;  // prefiltered, reused
  PrefilterBuffers m_buffers;
  RefineBuffers m_refine_buffers;
};

}  // namespace palace::stereo
