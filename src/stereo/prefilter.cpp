#include "palace/stereo/prefilter.hpp"

#include <algorithm>
#include <cstdint>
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

namespace {

// OpenCV's Laplacian with a 3-pixel aperture (its Sobel second derivatives summed: the kernel
// [2 0 2; 0 −8 0; 2 0 2]) of an 8-bit image into floats, the border replicated. The sums are
// integers, so the floats are OpenCV's exactly; but cv::Laplacian set up a filter object and its
// buffers on the heap at every call.
void Laplacian3(const cv::Mat& in, cv::Mat* out) {
  const int H = in.rows, W = in.cols;
  out->create(H, W, CV_32FC1);
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* up = in.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* mid = in.ptr<std::uint8_t>(y);
    const std::uint8_t* down = in.ptr<std::uint8_t>(std::min(y + 1, H - 1));
    float* o = out->ptr<float>(y);
    auto at = [&](int x) {  // any column, the border replicated
      const int l = std::max(x - 1, 0), r = std::min(x + 1, W - 1);
      return static_cast<float>(2 * (int{up[l]} + up[r] + down[l] + down[r]) - 8 * int{mid[x]});
    };
    o[0] = at(0);
    for (int x = 1; x + 1 < W; ++x)  // the interior without clamps, so that it vectorises
      o[x] = static_cast<float>(2 * (int{up[x - 1]} + up[x + 1] + down[x - 1] + down[x + 1]) -
                                8 * int{mid[x]});
    if (W > 1) o[W - 1] = at(W - 1);
  }
}

}  // namespace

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
    Laplacian3(b.smooth, &b.response);
    scale = -o.gain;  // bright blobs positive
  } else {
    cv::bilateralFilter(grey, b.smooth, -1, o.bilateral_range, 4.0 * o.sigma_px,
                        cv::BORDER_REPLICATE);
    cv::subtract(grey, b.smooth, b.response, cv::noArray(), CV_32F);
  }
  // 128 + scale·response, saturated to 8 bits, then clipped to ±cap, in place (cv::min and
  // cv::max with a scalar put it on the heap at every call).
  b.response.convertTo(*out, CV_8U, scale, 128.0);
  const auto lo = static_cast<std::uint8_t>(128 - o.cap),
             hi = static_cast<std::uint8_t>(128 + o.cap);
  for (int y = 0; y < out->rows; ++y) {
    std::uint8_t* p = out->ptr<std::uint8_t>(y);
    for (int x = 0; x < out->cols; ++x)
      p[x] = std::clamp(p[x], lo, hi);
  }
  return Status::Ok();
}

}  // namespace palace::stereo
