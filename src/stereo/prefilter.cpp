#include "palace/stereo/prefilter.hpp"

#include <opencv2/imgproc.hpp>
#include <string>

namespace palace::stereo {

Status ValidatePrefilter(const PrefilterOptions& o) {
  if (!(o.sigma_px >= 0.3 && o.sigma_px <= 5.0))
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: sigma must be in [0.3, 5] px");
  if (o.cap < 1 || o.cap > 127)
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: cap must be in [1, 127]");
  if (!(o.gain > 0 && o.gain <= 64))
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: gain must be in (0, 64]");
  if (!(o.bilateral_range > 0))
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: bilateral range must be > 0");
  return Status::Ok();
}

Status Prefilter(const cv::Mat& grey, const PrefilterOptions& o, cv::Mat* out) {
  PALACE_RETURN_IF_ERROR(ValidatePrefilter(o));
  if (grey.empty() || grey.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: needs a non-empty 8-bit grey image");
  cv::Mat response;  // CV_32F
  if (o.kind == PrefilterKind::kLaplacianOfGaussian) {
    cv::Mat blurred;
    cv::GaussianBlur(grey, blurred, cv::Size(), o.sigma_px, o.sigma_px, cv::BORDER_REPLICATE);
    cv::Laplacian(blurred, response, CV_32F, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    response *= -1.0;  // bright blobs positive
  } else {
    cv::Mat smooth;
    cv::bilateralFilter(grey, smooth, -1, o.bilateral_range, 4.0 * o.sigma_px,
                        cv::BORDER_REPLICATE);
    cv::Mat g, s;
    grey.convertTo(g, CV_32F);
    smooth.convertTo(s, CV_32F);
    response = g - s;
  }
  const double cap = o.cap;
  cv::Mat scaled = cv::min(cv::max(response * o.gain, -cap), cap);
  scaled.convertTo(*out, CV_8U, 1.0, 128.0);
  return Status::Ok();
}

}  // namespace palace::stereo
