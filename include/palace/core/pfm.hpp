// Portable Float Map (PFM) files: the float32 images palace exchanges between tools (range
// maps, disparity maps, 3D points), readable by OpenCV, Middlebury's tools and most viewers.
//
// Format: "Pf" (1 channel) or "PF" (3 channels), "width height", a scale whose sign gives the
// byte order (negative: little-endian), then rows from the BOTTOM of the image up. PfmImage
// holds rows top-down (palace's image convention); the I/O flips them. NaN and ±inf survive.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace {

struct PfmImage {
  int width = 0;
  int height = 0;
  int channels = 1;         // 1 or 3
  std::vector<float> data;  // row-major, top row first, channels interleaved

  float& at(int x, int y, int c = 0) {
    return data[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(x)) *
                    static_cast<std::size_t>(channels) +
                static_cast<std::size_t>(c)];
  }
};

// Writes little-endian. data must hold width·height·channels floats, top row first.
Status WritePfm(const std::string& path, const float* data, int width, int height, int channels);
// Reads either byte order; errors name the file and what is wrong (header, size, truncation).
Expected<PfmImage> ReadPfm(const std::string& path);
// The same from a stream (a file's bytes, or a string's for ParsePfm); source_name prefixes
// every message.
Expected<PfmImage> ReadPfm(std::istream& in, const std::string& source_name);
Expected<PfmImage> ParsePfm(const std::string& bytes, const std::string& source_name);

}  // namespace palace
