#include "palace/io/image_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace palace::io {
namespace {

namespace fs = std::filesystem;

Unexpected Fail(const std::string& path, const std::string& what,
                ErrorCode code = ErrorCode::kParseError) {
  return MakeError(code, path + ": " + what);
}

std::uint32_t Be16(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 8) | p[1];
}
std::uint32_t Be32(const unsigned char* p) {
  return (Be16(p) << 16) | Be16(p + 2);
}
std::uint32_t Le16(const unsigned char* p) {
  return (std::uint32_t{p[1]} << 8) | p[0];
}
std::uint32_t Le32(const unsigned char* p) {
  return (Le16(p + 2) << 16) | Le16(p);
}

// The header sizes are read as 64-bit signed values so that a lying header cannot overflow.
struct Claimed {
  std::string format;
  std::int64_t width = 0, height = 0;
  int channels = 0;
  std::int64_t min_file_bytes = 0;  // where the format fixes it (uncompressed rasters)
};

Expected<Claimed> PngHeader(const std::string& path, const std::vector<unsigned char>& b) {
  // Signature, then IHDR: length, "IHDR", width, height (big-endian), depth, colour type.
  if (b.size() < 26 || std::memcmp(b.data() + 12, "IHDR", 4) != 0)
    return Fail(path, "PNG header is cut short or has no IHDR chunk");
  static constexpr std::array<int, 7> kChannels = {1, 0, 3, 3, 2, 0, 4};
  const unsigned colour_type = b[25];
  return Claimed{"png", Be32(b.data() + 16), Be32(b.data() + 20),
                 colour_type < kChannels.size() ? kChannels[colour_type] : 0, 0};
}

// JPEG: the frame header (SOFn) after the markers before it.
Expected<Claimed> JpegHeader(const std::string& path, std::ifstream& in) {
  in.seekg(2);
  for (int markers = 0; markers < 4096; ++markers) {
    unsigned char m[2];
    if (!in.read(reinterpret_cast<char*>(m), 2)) break;
    if (m[0] != 0xFF) return Fail(path, "JPEG marker expected, the header is corrupt");
    while (m[1] == 0xFF)  // fill bytes
      if (!in.read(reinterpret_cast<char*>(m + 1), 1)) break;
    const unsigned code = m[1];
    if (code == 0x01 || (code >= 0xD0 && code <= 0xD7)) continue;  // no length
    if (code == 0xD9 || code == 0xDA) break;  // end, or scan data before any frame header
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) break;
    const std::uint32_t length = Be16(len);
    if (length < 2) return Fail(path, "JPEG segment length is corrupt");
    const bool frame = code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC;
    if (frame) {
      unsigned char f[6];
      if (length < 8 || !in.read(reinterpret_cast<char*>(f), 6)) break;
      const std::uint32_t height = Be16(f + 1), width = Be16(f + 3);
      if (height == 0)
        return Fail(path, "JPEG gives its height later in the stream (DNL), unsupported",
                    ErrorCode::kUnsupported);
      return Claimed{"jpeg", width, height, f[5] == 1 ? 1 : 3, 0};
    }
    in.seekg(length - 2, std::ios::cur);
  }
  return Fail(path, "JPEG has no frame header (cut short or corrupt)");
}

// PNM: "P1".."P6", then width, height (and maxval) separated by whitespace and # comments.
Expected<Claimed> PnmHeader(const std::string& path, const std::vector<unsigned char>& b) {
  const int kind = b[1] - '0';
  std::size_t i = 2;
  std::array<std::int64_t, 3> v{0, 0, 1};
  const int fields = (kind == 1 || kind == 4) ? 2 : 3;
  for (int f = 0; f < fields; ++f) {
    while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#')
        while (i < b.size() && b[i] != '\n')
          ++i;
      else
        ++i;
    }
    if (i >= b.size() || !std::isdigit(b[i])) return Fail(path, "PNM header is cut short");
    v[f] = 0;
    for (; i < b.size() && std::isdigit(b[i]); ++i)
      v[f] = std::min<std::int64_t>(v[f] * 10 + (b[i] - '0'), std::int64_t{1} << 40);
  }
  if (v[2] < 1 || v[2] > 65535) return Fail(path, "PNM maximum value must be 1..65535");
  Claimed c{"pnm", v[0], v[1], (kind == 3 || kind == 6) ? 3 : 1, 0};
  // Binary rasters have a known size: a truncated file is refused before it is decoded.
  const std::int64_t bytes_per_sample = v[2] > 255 ? 2 : 1;
  if (kind == 5 || kind == 6)
    c.min_file_bytes =
        static_cast<std::int64_t>(i) + 1 + c.width * c.height * c.channels * bytes_per_sample;
  if (kind == 4) c.min_file_bytes = static_cast<std::int64_t>(i) + 1 + (c.width + 7) / 8 * c.height;
  return c;
}

Expected<Claimed> BmpHeader(const std::string& path, const std::vector<unsigned char>& b) {
  if (b.size() < 26) return Fail(path, "BMP header is cut short");
  const std::uint32_t dib = Le32(b.data() + 14);
  Claimed c{"bmp", 0, 0, 0, 0};
  if (dib == 12) {  // OS/2 core header: 16-bit sizes
    c.width = Le16(b.data() + 18);
    c.height = Le16(b.data() + 20);
    return c;
  }
  if (b.size() < 34) return Fail(path, "BMP header is cut short");
  c.width = static_cast<std::int32_t>(Le32(b.data() + 18));
  c.height = static_cast<std::int32_t>(Le32(b.data() + 22));
  c.height = c.height < 0 ? -c.height : c.height;  // negative: rows stored top-down
  const std::uint32_t bits = Le16(b.data() + 28), compression = Le32(b.data() + 30);
  c.channels = bits <= 8 ? 0 : (bits == 32 ? 4 : 3);
  if (compression == 0 && bits >= 1 && bits <= 32 && c.width > 0)
    c.min_file_bytes =
        Le32(b.data() + 10) + (c.width * bits + 31) / 32 * 4 * c.height;  // rows padded to 4
  return c;
}

// TIFF: the first image file directory's ImageWidth (256), ImageLength (257) and
// SamplesPerPixel (277).
Expected<Claimed> TiffHeader(const std::string& path, std::ifstream& in, bool little) {
  auto u16 = [&](const unsigned char* p) { return little ? Le16(p) : Be16(p); };
  auto u32 = [&](const unsigned char* p) { return little ? Le32(p) : Be32(p); };
  unsigned char h[8];
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(h), 8)) return Fail(path, "TIFF header is cut short");
  if (u16(h + 2) != 42) return Fail(path, "BigTIFF is unsupported", ErrorCode::kUnsupported);
  in.seekg(u32(h + 4));
  unsigned char n[2];
  if (!in.read(reinterpret_cast<char*>(n), 2)) return Fail(path, "TIFF directory is missing");
  Claimed c{"tiff", 0, 0, 1, 0};
  for (std::uint32_t e = 0, count = u16(n); e < count; ++e) {
    unsigned char entry[12];
    if (!in.read(reinterpret_cast<char*>(entry), 12))
      return Fail(path, "TIFF directory is cut short");
    const std::uint32_t tag = u16(entry), type = u16(entry + 2);
    const std::int64_t value = type == 3 ? u16(entry + 8) : u32(entry + 8);  // SHORT or LONG
    if (tag == 256) c.width = value;
    if (tag == 257) c.height = value;
    if (tag == 277) c.channels = static_cast<int>(std::min<std::int64_t>(value, 64));
  }
  return c;
}

}  // namespace

Status CheckImageSize(const std::string& what, std::int64_t width_px, std::int64_t height_px,
                      const ImageLimits& limits) {
  const std::string size = std::to_string(width_px) + "x" + std::to_string(height_px);
  if (width_px < 1 || height_px < 1)
    return MakeError(ErrorCode::kInvalidArgument, what + ": size " + size + " is empty");
  if (width_px > limits.max_side_px || height_px > limits.max_side_px ||
      width_px * height_px > limits.max_pixels)
    return MakeError(ErrorCode::kInvalidArgument,
                     what + ": size " + size + " is beyond palace's image limits (" +
                         std::to_string(limits.max_side_px) + " px a side, " +
                         std::to_string(limits.max_pixels) + " pixels)");
  return Status::Ok();
}

Expected<ImageHeader> ReadImageHeader(const std::string& path, const ImageLimits& limits) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return Fail(path, "no such file", ErrorCode::kNotFound);
  if (fs::is_directory(st)) return Fail(path, "is a directory, not an image", ErrorCode::kIoError);
  const auto file_bytes = static_cast<std::int64_t>(fs::file_size(path, ec));
  if (ec) return Fail(path, "cannot read (" + ec.message() + ")", ErrorCode::kIoError);
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(path, "cannot open for reading", ErrorCode::kIoError);
  if (file_bytes == 0) return Fail(path, "is empty (0 bytes), not an image");
  std::vector<unsigned char> b(512);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
  b.resize(static_cast<std::size_t>(in.gcount()));
  in.clear();

  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  Expected<Claimed> claimed = Fail(path, "");
  if (b.size() >= 8 && std::memcmp(b.data(), kPng, 8) == 0) {
    claimed = PngHeader(path, b);
  } else if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    claimed = JpegHeader(path, in);
  } else if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && std::isspace(b[2])) {
    claimed = PnmHeader(path, b);
  } else if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') {
    claimed = BmpHeader(path, b);
  } else if (b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I') || (b[0] == 'M' && b[1] == 'M'))) {
    claimed = TiffHeader(path, in, b[0] == 'I');
  } else {
    return Fail(path, "not an image palace reads (PNG, JPEG, PNM, BMP or TIFF)");
  }
  if (!claimed) return claimed.error();
  if (Status s = CheckImageSize(path + " (" + claimed->format + " header)", claimed->width,
                                claimed->height, limits);
      !s)
    return s.error();
  if (claimed->min_file_bytes > file_bytes)
    return Fail(path, "is cut short: its " + claimed->format + " raster needs " +
                          std::to_string(claimed->min_file_bytes) + " bytes, the file has " +
                          std::to_string(file_bytes));
  if (claimed->format == "png") {
    // libpng reports a truncated stream on stderr itself ("libpng error: Read Error"): walk
    // the chunks to IEND first (lengths only, no decoding).
    std::int64_t at = 8;
    bool has_end = false;
    for (int chunks = 0; chunks < (1 << 20) && at + 12 <= file_bytes; ++chunks) {
      unsigned char c[8];
      in.seekg(at);
      if (!in.read(reinterpret_cast<char*>(c), 8)) break;
      if (std::memcmp(c + 4, "IEND", 4) == 0) {
        has_end = true;
        break;
      }
      at += 12 + static_cast<std::int64_t>(Be32(c));
    }
    if (!has_end) return Fail(path, "is cut short: the PNG stream has no IEND chunk");
  }
  if (claimed->format == "jpeg") {
    // libjpeg fills a truncated scan with grey and only warns: insist on the end marker in
    // the last bytes (cameras may append a little after it).
    const std::int64_t tail = std::min<std::int64_t>(file_bytes, 4096);
    std::vector<unsigned char> t(static_cast<std::size_t>(tail));
    in.seekg(file_bytes - tail);
    in.read(reinterpret_cast<char*>(t.data()), tail);
    bool has_end = false;
    for (std::size_t i = 0; i + 1 < t.size(); ++i)
      has_end = has_end || (t[i] == 0xFF && t[i + 1] == 0xD9);
    if (!has_end) return Fail(path, "is cut short: the JPEG stream has no end marker");
  }
  return ImageHeader{claimed->format, static_cast<int>(claimed->width),
                     static_cast<int>(claimed->height), claimed->channels};
}

Expected<cv::Mat> ReadImage(const std::string& path, ImageColour colour,
                            const ImageLimits& limits) {
  auto header = ReadImageHeader(path, limits);
  if (!header) return header.error();
  const int flags = colour == ImageColour::kGrey     ? cv::IMREAD_GRAYSCALE
                    : colour == ImageColour::kColour ? cv::IMREAD_COLOR
                                                     : cv::IMREAD_UNCHANGED;
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return Fail(path, std::string("cannot decode the image: ") + e.err);
  }
  if (image.empty())
    return Fail(path, "cannot decode the " + header->format + " raster (corrupt?)");
  // EXIF orientation may turn a JPEG a quarter turn when it is converted.
  const bool as_claimed = image.cols == header->width_px && image.rows == header->height_px;
  const bool turned = image.cols == header->height_px && image.rows == header->width_px;
  if (!as_claimed && !(turned && header->format == "jpeg"))
    return Fail(path, "decoded as " + std::to_string(image.cols) + "x" +
                          std::to_string(image.rows) + ", but its header says " +
                          std::to_string(header->width_px) + "x" +
                          std::to_string(header->height_px));
  return image;
}

Status WriteImage(const std::string& path, const cv::Mat& image) {
  try {
    if (cv::imwrite(path, image)) return Status::Ok();
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kIoError, path + ": cannot write the image: " + e.err);
  }
  return MakeError(ErrorCode::kIoError,
                   path +
                       ": cannot write the image (no such folder, or an extension OpenCV does "
                       "not write)");
}

void SilenceOpenCvLogging() {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
}

}  // namespace palace::io
