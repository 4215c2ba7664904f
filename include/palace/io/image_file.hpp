// Image files in and out, bounded: every tool and library that reads an image from disk goes
// through ReadImage, which checks the size the file's header claims against ImageLimits before
// anything is decoded or allocated, and turns every decoder failure into an Error naming the
// file. A lying header (a 100 000 × 100 000 PNG of a few bytes), a truncated raster, a directory
// or a text file named .png all end in a message, never in an abort or a 40 GB allocation.
//
// Formats whose header palace reads itself: PNG, JPEG, PNM (PBM/PGM/PPM), BMP and TIFF. Any
// other file is refused by name (OpenCV would decode it, but its own size check comes after
// the header is trusted and throws).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "palace/camera/image_size.hpp"
#include "palace/core/expected.hpp"

namespace palace::io {

// The largest image palace reads (camera/image_size.hpp gives the reasons).
struct ImageLimits {
  int max_side_px = camera::kMaxImageSidePx;
  std::int64_t max_pixels = camera::kMaxImagePixels;
};

// What an image file's header says, read without decoding the raster.
struct ImageHeader {
  std::string format;  // "png", "jpeg", "pnm", "bmp", "tiff"
  int width_px = 0;
  int height_px = 0;
  int channels = 0;  // 0 where the header does not say plainly
};

// Reads and checks an image file's header. Errors (each naming the path): missing, a
// directory, empty, not an image palace knows, a header that is cut short or claims a size of
// zero or beyond the limits.
Expected<ImageHeader> ReadImageHeader(const std::string& path, const ImageLimits& limits = {});

// Checks a size against the limits; `what` names it in the message ("left.png", "Dimensions").
Status CheckImageSize(const std::string& what, std::int64_t width_px, std::int64_t height_px,
                      const ImageLimits& limits = {});

enum class ImageColour {
  kUnchanged,  // as stored (8- or 16-bit, 1, 3 or 4 channels)
  kGrey,       // 8-bit, one channel
  kColour,     // 8-bit, three channels (BGR)
};

// Decodes an image after ReadImageHeader accepted it. The decoded size must be the header's
// (a raster that is truncated or corrupt is refused, not returned half grey).
Expected<cv::Mat> ReadImage(const std::string& path, ImageColour colour = ImageColour::kUnchanged,
                            const ImageLimits& limits = {});

// Writes an image (the format from the extension); errors name the path.
Status WriteImage(const std::string& path, const cv::Mat& image);

// Quietens OpenCV's own logging (its "[ WARN:0@...]" lines on stderr): palace reports what
// went wrong itself. Tools call it at start-up; libraries never change global state.
void SilenceOpenCvLogging();

}  // namespace palace::io
