// The size of the imager a camera model describes.
#pragma once

#include <cstdint>

namespace palace::camera {

// The largest image palace handles, in files (palace::io::ImageLimits) and camera models alike.
// 16 384 px a side is OpenGL's and OSMesa's framebuffer limit and well above any camera the
// project flies; 64 Mpx (256 MB as 32-bit floats, the largest per-pixel map the tools make)
// bounds what one image can cost in memory.
inline constexpr int kMaxImageSidePx = 16384;
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

// Width and height in pixels; 0 × 0 when a model file does not say (e.g. a bare CAHVOR
// text file without a "Dimensions" line).
struct ImageSize {
  int width_px = 0;
  int height_px = 0;

  bool known() const { return width_px > 0 && height_px > 0; }
  bool operator==(const ImageSize&) const = default;
};

}  // namespace palace::camera
