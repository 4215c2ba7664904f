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

Status Prefilter(const cv::Mat& grey, const PrefilterOptions& o, cv::Mat* out,
                 PrefilterBuffers* buffers) {
  PALACE_RETURN_IF_ERROR(ValidatePrefilter(o));
  if (grey.empty() || grey.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: needs a non-empty 8-bit grey image");
  PrefilterBuffers local;
  PrefilterBuffers& b = buffers ? *buffers : local;
  double scale = o.gain;  // response → grey levels
  if (o.kind == PrefilterKind::kLaplacianOfGaussian) {
    cv::GaussianBlur(grey, b.smooth, cv::Size(), o.sigma_px, o.sigma_px, cv::BORDER_REPLICATE);
    cv::Laplacian(b.smooth, b.response, CV_32F, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    scale = -o.gain;  // bright blobs positive
  } else {
    cv::bilateralFilter(grey, b.smooth, -1, o.bilateral_range, 4.0 * o.sigma_px,
                        cv::BORDER_REPLICATE);
    cv::subtract(grey, b.smooth, b.response, cv::noArray(), CV_32F);
  }
  // 128 + scale·response, saturated to 8 bits, then clipped to ±cap (in place: no temporaries).
  b.response.convertTo(*out, CV_8U, scale, 128.0);
  cv::min(*out, cv::Scalar(128 + o.cap), *out);
  cv::max(*out, cv::Scalar(128 - o.cap), *out);
  return Status::Ok();
}

}  // namespace palace::stereo
