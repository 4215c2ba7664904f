// The size of the imager a camera model describes.
#pragma once

namespace palace::camera {

// Width and height in pixels; 0 × 0 when a model file does not say (e.g. a bare CAHVOR
// text file without a "Dimensions" line).
struct ImageSize {
  int width_px = 0;
  int height_px = 0;

  bool known() const { return width_px > 0 && height_px > 0; }
  bool operator==(const ImageSize&) const = default;
};

}  // namespace palace::camera
