#include "palace/stereo/remap_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace palace::stereo {
namespace {

// cv::remap's fixed point: 1/32 px (INTER_BITS 5), weights in 2⁻¹⁵ (INTER_REMAP_COEF_BITS).
constexpr int kFractionBits = 5, kFractions = 1 << kFractionBits;
constexpr int kWeightBits = 15;

std::string SizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// cvRound(v·32) of a float, saturated to int (as saturate_cast<int>): round half to even.
int FixedPoint(float v) {
  const float scaled = v * static_cast<float>(kFractions);  // exact: a power of two
  // NaN too: outside the source on every CPU (OpenCV's conversion makes it 0 on aarch64).
  if (!(scaled > -2147483520.0f)) return std::numeric_limits<int>::min();
  if (!(scaled < 2147483520.0f)) return std::numeric_limits<int>::max();
  return static_cast<int>(std::nearbyint(scaled));
}

}  // namespace

Expected<RemapTable> RemapTable::Create(const cv::Mat& map_x, const cv::Mat& map_y,
                                        cv::Size source) {
  if (map_x.empty() || map_x.type() != CV_32FC1 || map_y.type() != CV_32FC1 ||
      map_x.size() != map_y.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "remap table: the maps must be two CV_32FC1 images of one size");
  if (source.width < 2 || source.height < 2 || source.width > 32767 || source.height > 32767)
    return MakeError(ErrorCode::kInvalidArgument,
                     "remap table: the source must be 2x2 to 32767x32767, not " + SizeText(source));
  RemapTable t;
  t.m_source = source;
  t.m_output = map_x.size();
  t.m_taps.resize(map_x.total());
  const int W = source.width, H = source.height;
  Tap* tap = t.m_taps.data();
  for (int v = 0; v < map_x.rows; ++v) {
    const float* mx = map_x.ptr<float>(v);
    const float* my = map_y.ptr<float>(v);
    for (int u = 0; u < map_x.cols; ++u, ++tap) {
      const int X = FixedPoint(mx[u]), Y = FixedPoint(my[u]);
      const int sx = X >> kFractionBits, sy = Y >> kFractionBits;  // floor
      const int fx = X & (kFractions - 1), fy = Y & (kFractions - 1);
      // The products of 1/32 steps are exact, so OpenCV's table needs no rounding fix-up:
      // (32 − fx)(32 − fy)·32 … in 2⁻¹⁵.
      const int weight[2][2] = {{(kFractions - fx) * (kFractions - fy), fx * (kFractions - fy)},
                                {(kFractions - fx) * fy, fx * fy}};
      // Move the read inside: every tap inside the source lands on one of the four slots of
      // (bx, by); a tap outside weighs 0 (the border value).
      const int bx = std::clamp(sx, 0, W - 2), by = std::clamp(sy, 0, H - 2);
      tap->x = static_cast<std::int16_t>(bx);
      tap->y = static_cast<std::int16_t>(by);
      std::fill_n(tap->w, 4, std::uint16_t{0});
      const bool outside = sx >= W || sx + 1 < 0 || sy >= H || sy + 1 < 0;
      if (outside) continue;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const int x = sx + i, y = sy + j;
          if (x < 0 || x >= W || y < 0 || y >= H) continue;
          tap->w[2 * (y - by) + (x - bx)] =
              static_cast<std::uint16_t>(weight[j][i] << (kWeightBits - 2 * kFractionBits));
        }
    }
  }
  return t;
}

Status RemapTable::Apply(const cv::Mat& image, cv::Mat* out) const {
  if (m_taps.empty()) return MakeError(ErrorCode::kInvalidArgument, "remap: the table is empty");
  if (image.type() != CV_8UC1 || image.size() != m_source)
    return MakeError(ErrorCode::kInvalidArgument, "remap: the image must be 8-bit grey " +
                                                      SizeText(m_source) + ", is " +
                                                      SizeText(image.size()));
  out->create(m_output, CV_8UC1);
  const std::uint8_t* src = image.data;
  const auto step = static_cast<std::ptrdiff_t>(image.step);
  const Tap* tap = m_taps.data();
  for (int v = 0; v < m_output.height; ++v) {
    std::uint8_t* o = out->ptr<std::uint8_t>(v);
    for (int u = 0; u < m_output.width; ++u, ++tap) {
      const std::uint8_t* s = src + tap->y * step + tap->x;
      const std::uint32_t sum = tap->w[0] * std::uint32_t{s[0]} + tap->w[1] * std::uint32_t{s[1]} +
                                tap->w[2] * std::uint32_t{s[step]} +
                                tap->w[3] * std::uint32_t{s[step + 1]};
      o[u] = static_cast<std::uint8_t>((sum + (1u << (kWeightBits - 1))) >> kWeightBits);
    }
  }
  return Status::Ok();
}

}  // namespace palace::stereo
