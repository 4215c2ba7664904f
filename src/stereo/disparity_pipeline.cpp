#include "palace/stereo/disparity_pipeline.hpp"

#include <chrono>

#include "palace/core/time.hpp"

namespace palace::stereo {

Expected<RectifiedDisparity> RectifiedDisparity::Create(const DisparityOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidatePrefilter(options.prefilter));
  PALACE_RETURN_IF_ERROR(ValidateRefineOptions(options.refine));
  auto matcher = DisparityMatcher::Create(options.match);
  if (!matcher) return matcher.error();
  RectifiedDisparity d(std::move(*matcher));
  d.m_options = options;
  return d;
}

Status RectifiedDisparity::Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity,
                                   StageTimes* times, RefineStats* refine) {
  if (left.empty() || right.empty())
    return MakeError(ErrorCode::kInvalidArgument, "stereo: an image is empty");
  if (left.size() != right.size() || left.type() != right.type())
    return MakeError(ErrorCode::kInvalidArgument,
                     "stereo: the left and right images differ in size or type");
  const auto t0 = std::chrono::steady_clock::now();
  PALACE_RETURN_IF_ERROR(Prefilter(left, m_options.prefilter, &m_left, &m_buffers));
  // The census cost reads the raw right image only (disparity_matcher.hpp).
  const bool census = m_options.match.cost == MatchCost::kCensus;
  if (!census) PALACE_RETURN_IF_ERROR(Prefilter(right, m_options.prefilter, &m_right, &m_buffers));
  const double prefilter_ms = MsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  PALACE_RETURN_IF_ERROR(
      m_matcher.Compute(m_left, census ? right : m_right, disparity, &left, &right));
  const double disparity_ms = MsSince(t1);
  const auto t2 = std::chrono::steady_clock::now();
  if (refine != nullptr) *refine = RefineStats{};
  if (left.type() == CV_8UC1)
    PALACE_RETURN_IF_ERROR(
        RefineDisparity(left, right, m_options.refine, &m_refine_buffers, disparity, refine));
  if (times) {
    times->prefilter_ms = prefilter_ms;
    times->disparity_ms = disparity_ms;
    times->refine_ms = MsSince(t2);
    times->total_ms = MsSince(t0);
  }
  return Status::Ok();
}

}  // namespace palace::stereo
