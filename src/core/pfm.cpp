#include "palace/core/pfm.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "palace/camera/image_size.hpp"

namespace palace {
namespace {

constexpr int kMaxSide = camera::kMaxImageSidePx;

Error FileError(const std::string& path, const std::string& what) {
  return Error{ErrorCode::kParseError, path + ": " + what};
}

float SwapBytes(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  u = ((u & 0xffu) << 24) | ((u & 0xff00u) << 8) | ((u >> 8) & 0xff00u) | (u >> 24);
  std::memcpy(&v, &u, 4);
  return v;
}

}  // namespace

Status WritePfm(const std::string& path, const float* data, int width, int height, int channels) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
    return FileError(path, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is not writable as PFM");
  if (channels != 1 && channels != 3)
    return FileError(path, "PFM holds 1 or 3 channels, not " + std::to_string(channels));
  std::ofstream out(path, std::ios::binary);
  if (!out) return Error{ErrorCode::kIoError, path + ": cannot open for writing"};
  const bool little = std::endian::native == std::endian::little;
  out << (channels == 3 ? "PF" : "Pf") << "\n"
      << width << " " << height << "\n"
      << (little ? "-1.0" : "1.0") << "\n";
  const auto row_floats = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  for (int y = height - 1; y >= 0; --y) {
    out.write(reinterpret_cast<const char*>(data + static_cast<std::size_t>(y) * row_floats),
              static_cast<std::streamsize>(row_floats * sizeof(float)));
  }
  if (!out) return Error{ErrorCode::kIoError, path + ": write failed"};
  return Status::Ok();
}

Expected<PfmImage> ReadPfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIoError, path + ": cannot open"};
  return ReadPfm(in, path);
}

Expected<PfmImage> ParsePfm(const std::string& bytes, const std::string& source_name) {
  std::istringstream in(bytes, std::ios::binary);
  return ReadPfm(in, source_name);
}

Expected<PfmImage> ReadPfm(std::istream& in, const std::string& path) {
  std::string magic;
  in >> magic;
  if (magic != "Pf" && magic != "PF")
    return FileError(path, "not a PFM file (starts with '" + magic.substr(0, 8) + "')");
  PfmImage image;
  image.channels = magic == "PF" ? 3 : 1;
  double scale = 0;
  if (!(in >> image.width >> image.height >> scale))
    return FileError(path, "PFM header needs width, height and scale");
  if (image.width < 1 || image.height < 1 || image.width > kMaxSide || image.height > kMaxSide ||
      std::int64_t{image.width} * image.height > camera::kMaxImagePixels)
    return FileError(path, "PFM size " + std::to_string(image.width) + "x" +
                               std::to_string(image.height) + " is beyond palace's image limits (" +
                               std::to_string(kMaxSide) + " px a side, " +
                               std::to_string(camera::kMaxImagePixels) + " pixels)");
  if (!std::isfinite(scale) || scale == 0) return FileError(path, "PFM scale must be non-zero");
  in.get();  // the single whitespace byte before the raster
  const bool file_little = scale < 0;
  const bool swap = file_little != (std::endian::native == std::endian::little);
  const auto row_floats =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels);
  // A header that claims more than the file holds is refused before the raster is allocated.
  const std::streamoff raster_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff file_bytes = in.tellg();
  in.seekg(raster_start);
  const auto raster_bytes = static_cast<std::streamoff>(row_floats * sizeof(float)) * image.height;
  if (raster_start < 0 || file_bytes - raster_start < raster_bytes)
    return FileError(path, "PFM raster is truncated: " + std::to_string(image.width) + "x" +
                               std::to_string(image.height) + " needs " +
                               std::to_string(raster_bytes) + " bytes, the file has " +
                               std::to_string(file_bytes - raster_start));
  image.data.resize(row_floats * static_cast<std::size_t>(image.height));
  for (int y = image.height - 1; y >= 0; --y) {
    float* row = image.data.data() + static_cast<std::size_t>(y) * row_floats;
    in.read(reinterpret_cast<char*>(row), static_cast<std::streamsize>(row_floats * sizeof(float)));
    if (!in) return FileError(path, "PFM raster is truncated");
    if (swap)
      for (std::size_t i = 0; i < row_floats; ++i)
        row[i] = SwapBytes(row[i]);
  }
  return image;
}

}  // namespace palace
