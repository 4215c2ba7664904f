#include "palace/stereo/prefilter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "simd_targets.hpp"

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
  if (o.threads < 1 || o.threads > 64)
    return MakeError(ErrorCode::kInvalidArgument,
                     "prefilter: threads must be 1..64, got " + std::to_string(o.threads));
  return Status::Ok();
}

namespace {

// The 8-bit output of a response: 128 + scale·response rounded (to even, as convertTo) and
// clipped to 128 ± cap (inside 0…255, so the clip is also convertTo's saturation).
struct ToGrey {
  float scale;
  float lo, hi;
  std::uint8_t operator()(float response) const {
    return static_cast<std::uint8_t>(std::clamp(std::nearbyint(scale * response + 128.0f), lo, hi));
  }
};

// OpenCV's Laplacian with a 3-pixel aperture (its Sobel second derivatives summed: the kernel
// [2 0 2; 0 −8 0; 2 0 2]) of an 8-bit image, the border replicated, straight to 8 bits. The sums
// are integers, so they are OpenCV's exactly; but cv::Laplacian set up a filter object and its
// buffers on the heap at every call, and cv::Mat::convertTo another buffer. Built for AVX2 and
// the baseline (whose rounding of floats does not vectorise).
PALACE_CLONES_AVX2 void Laplacian3ToGrey(const cv::Mat& in, const ToGrey& grey, cv::Mat* out) {
  const int H = in.rows, W = in.cols;
  out->create(H, W, CV_8UC1);
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* up = in.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* mid = in.ptr<std::uint8_t>(y);
    const std::uint8_t* down = in.ptr<std::uint8_t>(std::min(y + 1, H - 1));
    std::uint8_t* o = out->ptr<std::uint8_t>(y);
    auto at = [&](int x) {  // any column, the border replicated
      const int l = std::max(x - 1, 0), r = std::min(x + 1, W - 1);
      return grey(
          static_cast<float>(2 * (int{up[l]} + up[r] + down[l] + down[r]) - 8 * int{mid[x]}));
    };
    o[0] = at(0);
    for (int x = 1; x + 1 < W; ++x)  // the interior without clamps, so that it vectorises
      o[x] = grey(static_cast<float>(2 * (int{up[x - 1]} + up[x + 1] + down[x - 1] + down[x + 1]) -
                                     8 * int{mid[x]}));
    if (W > 1) o[W - 1] = at(W - 1);
  }
}

}  // namespace

Status Prefilter(const cv::Mat& grey, const PrefilterOptions& o, cv::Mat* out,
                 PrefilterBuffers* buffers) {
  PALACE_RETURN_IF_ERROR(ValidatePrefilter(o));
  if (grey.empty() || grey.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument, "prefilter: needs a non-empty 8-bit grey image");
  std::optional<PrefilterBuffers> local;  // made only without the caller's (its blur allocates)
  PrefilterBuffers& b = buffers ? *buffers : local.emplace();
  const auto lo = static_cast<float>(128 - o.cap), hi = static_cast<float>(128 + o.cap);
  if (o.kind == PrefilterKind::kLaplacianOfGaussian) {
    if (b.blur.sigma_px() != o.sigma_px) b.blur = GaussianBlur8u(o.sigma_px);
    b.blur.Apply(grey, &b.smooth);
    Laplacian3ToGrey(b.smooth, ToGrey{static_cast<float>(-o.gain), lo, hi}, out);  // bright > 128
    return Status::Ok();
  }
  if (b.bilateral.sigma_space_px() != 4.0 * o.sigma_px ||
      b.bilateral.sigma_range_dn() != o.bilateral_range)
    b.bilateral = BilateralFilter8u(4.0 * o.sigma_px, o.bilateral_range);
  b.bilateral.Apply(grey, &b.smooth, o.threads);
  out->create(grey.size(), CV_8UC1);
  const ToGrey to_grey{static_cast<float>(o.gain), lo, hi};
  for (int y = 0; y < out->rows; ++y) {
    const std::uint8_t* g = grey.ptr<std::uint8_t>(y);
    const std::uint8_t* m = b.smooth.ptr<std::uint8_t>(y);
    std::uint8_t* p = out->ptr<std::uint8_t>(y);
    for (int x = 0; x < out->cols; ++x)  // image − its edge-preserving mean
      p[x] = to_grey(static_cast<float>(int{g[x]} - int{m[x]}));
  }
  return Status::Ok();
}

}  // namespace palace::stereo
