#include "palace/bus/image_codec.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "palace/io/image_file.hpp"

namespace palace::bus {
namespace {

using Bytes = std::vector<std::uint8_t>;

Unexpected Refuse(const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, "stereo_image_pair_t: " + what);
}

std::string SizeText(std::int64_t width, std::int64_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::uint32_t ReadBe16(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 8) | p[1];
}
std::uint32_t ReadBe32(const std::uint8_t* p) {
  return (ReadBe16(p) << 16) | ReadBe16(p + 2);
}

Status CheckInputImage(const char* name, const cv::Mat& image) {
  if (image.empty()) return MakeError(ErrorCode::kInvalidArgument, std::string(name) + " is empty");
  if (image.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " must be CV_8UC1 (8-bit grey), not type " +
                         std::to_string(image.type()) + " with " +
                         std::to_string(image.channels()) + " channel(s)");
  return io::CheckImageSize(name, image.cols, image.rows);
}

// Raw rows, packed (the source may be a view into a larger image). resize() keeps the
// vector's capacity, so the same size allocates nothing after the first pair.
void PackGray8(const cv::Mat& image, Bytes* out) {
  const auto row_bytes = static_cast<std::size_t>(image.cols);
  out->resize(row_bytes * static_cast<std::size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r)
    std::memcpy(out->data() + static_cast<std::size_t>(r) * row_bytes, image.ptr(r), row_bytes);
}

Status Compress(const char* name, const cv::Mat& image, ImageEncoding encoding, int jpeg_quality,
                Bytes* out) {
  // imencode clears the vector and appends to it: its capacity is reused.
  // PNG level 1: OpenCV's default, the fastest; higher levels cost several times the time
  // for a few per cent of size on rendered and camera images.
  const bool png = encoding == ImageEncoding::kPng;
  const std::vector<int> params = png ? std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 1}
                                      : std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  try {
    if (cv::imencode(png ? ".png" : ".jpg", image, *out, params)) return Status::Ok();
  } catch (const cv::Exception& e) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        std::string(name) + ": " + ImageEncodingName(encoding) + " encoding failed: " + e.err);
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   std::string(name) + ": " + ImageEncodingName(encoding) + " encoding failed");
}

Status EncodeOne(const char* name, const cv::Mat& image, ImageEncoding encoding, int jpeg_quality,
                 Bytes* data, std::int32_t* size) {
  if (encoding == ImageEncoding::kGray8)
    PackGray8(image, data);
  else
    PALACE_RETURN_IF_ERROR(Compress(name, image, encoding, jpeg_quality, data));
  // Within the limits (64 Mpx) even a PNG that grows a little stays far below 2^31 bytes.
  if (data->size() > static_cast<std::size_t>(INT32_MAX))
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(name) + ": encoded image is over 2^31 bytes");
  *size = static_cast<std::int32_t>(data->size());
  return Status::Ok();
}

// PNG: the signature, IHDR (8-bit grey, the message's size) and a chunk walk to IEND by
// lengths alone, before libpng sees the data: libpng reports a cut stream on stderr and
// would decode a header's size without knowing the message's.
Status CheckPngHeader(const std::string& field, const Bytes& b, int width, int height) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() < 33 || std::memcmp(b.data(), kSignature, 8) != 0 ||
      std::memcmp(b.data() + 12, "IHDR", 4) != 0)
    return Refuse(field + " is not a PNG stream (no PNG signature and IHDR chunk in its " +
                  std::to_string(b.size()) + " bytes)");
  const std::int64_t png_width = ReadBe32(b.data() + 16), png_height = ReadBe32(b.data() + 20);
  if (png_width != width || png_height != height)
    return Refuse(field + " is a " + SizeText(png_width, png_height) +
                  " PNG, but width x height says " + SizeText(width, height));
  const unsigned depth = b[24], colour_type = b[25];
  if (depth != 8 || colour_type != 0)
    return Refuse(field + " is a PNG of bit depth " + std::to_string(depth) + ", colour type " +
                  std::to_string(colour_type) + "; it must be 8-bit grey (depth 8, type 0)");
  const auto bytes = static_cast<std::int64_t>(b.size());
  for (std::int64_t at = 8; at + 12 <= bytes;) {
    if (std::memcmp(b.data() + at + 4, "IEND", 4) == 0) return Status::Ok();
    at += 12 + static_cast<std::int64_t>(ReadBe32(b.data() + at));
  }
  return Refuse(field + " is cut short: its PNG stream has no IEND chunk");
}

// JPEG: the frame header (SOFn) after the markers before it, and the end marker (EOI) in the
// last bytes. libjpeg fills a cut scan with grey and only warns, so the end is checked here.
Status CheckJpegHeader(const std::string& field, const Bytes& b, int width, int height) {
  if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8 || b[2] != 0xFF)
    return Refuse(field + " is not a JPEG stream (no start-of-image marker in its " +
                  std::to_string(b.size()) + " bytes)");
  std::size_t at = 2;
  bool frame_found = false;
  for (int markers = 0; markers < 4096 && !frame_found; ++markers) {
    if (at + 4 > b.size()) break;
    if (b[at] != 0xFF) return Refuse(field + ": JPEG marker expected, the header is corrupt");
    const unsigned code = b[at + 1];
    if (code == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (code == 0x01 || (code >= 0xD0 && code <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    if (code == 0xD9 || code == 0xDA) break;  // end, or scan data before any frame header
    const std::uint32_t length = ReadBe16(b.data() + at + 2);
    if (length < 2) return Refuse(field + ": JPEG segment length is corrupt");
    const bool frame = code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC;
    if (frame) {
      if (length < 8 || at + 10 > b.size()) break;
      const std::uint8_t* f = b.data() + at + 4;
      const std::int64_t jpeg_height = ReadBe16(f + 1), jpeg_width = ReadBe16(f + 3);
      if (jpeg_width != width || jpeg_height != height)
        return Refuse(field + " is a " + SizeText(jpeg_width, jpeg_height) +
                      " JPEG, but width x height says " + SizeText(width, height));
      if (f[0] != 8 || f[5] != 1)
        return Refuse(field + " is a JPEG of " + std::to_string(f[0]) + "-bit samples and " +
                      std::to_string(f[5]) + " component(s); it must be 8-bit grey (1 component)");
      frame_found = true;
    }
    at += 2 + length;
  }
  if (!frame_found) return Refuse(field + " has no JPEG frame header (cut short or corrupt)");
  // 0xFF 0xD9 cannot occur inside entropy-coded data (0xFF is stuffed there), so finding it
  // near the end means the stream ends; a camera may append a few bytes after it.
  const std::size_t tail_start = b.size() - std::min<std::size_t>(b.size(), 4096);
  for (std::size_t i = b.size() - 1; i > tail_start; --i)
    if (b[i - 1] == 0xFF && b[i] == 0xD9) return Status::Ok();
  return Refuse(field + " is cut short: its JPEG stream has no end-of-image marker");
}

Status DecodeOne(const std::string& side, const palace::stereo_image_pair_t& msg,
                 ImageEncoding encoding, std::int32_t size, const Bytes& data, cv::Mat* out) {
  const std::string field = side + "_data";
  if (size < 0) return Refuse(side + "_size = " + std::to_string(size) + " is negative");
  if (static_cast<std::size_t>(size) != data.size())
    return Refuse(side + "_size = " + std::to_string(size) + " bytes, but " + field + " holds " +
                  std::to_string(data.size()));
  const std::int64_t pixels = std::int64_t{msg.width} * msg.height;
  // create() keeps a view into a larger image as it is; the copies below need packed rows.
  if (!out->isContinuous()) out->release();
  if (encoding == ImageEncoding::kGray8) {
    if (size != pixels)
      return Refuse(side + "_size = " + std::to_string(size) + " bytes, but gray8 at " +
                    SizeText(msg.width, msg.height) + " needs " + std::to_string(pixels));
    out->create(msg.height, msg.width, CV_8UC1);
    std::memcpy(out->data, data.data(), data.size());
    return Status::Ok();
  }
  if (encoding == ImageEncoding::kPng)
    PALACE_RETURN_IF_ERROR(CheckPngHeader(field, data, msg.width, msg.height));
  else
    PALACE_RETURN_IF_ERROR(CheckJpegHeader(field, data, msg.width, msg.height));
  // A view of the message's bytes, not a copy; imdecode only reads it.
  const cv::Mat buffer(1, size, CV_8UC1, const_cast<std::uint8_t*>(data.data()));
  try {
    cv::imdecode(buffer, cv::IMREAD_UNCHANGED, out);
  } catch (const cv::Exception& e) {
    return Refuse(field + ": the " + ImageEncodingName(encoding) + " decoder failed: " + e.err);
  }
  if (out->empty())
    return Refuse(field + ": the " + std::string(ImageEncodingName(encoding)) +
                  " decoder rejected the raster (corrupt?)");
  if (out->type() != CV_8UC1 || out->cols != msg.width || out->rows != msg.height)
    return Refuse(field + " decoded as a " + SizeText(out->cols, out->rows) + " image of " +
                  std::to_string(out->channels()) + " channel(s), not 8-bit grey at " +
                  SizeText(msg.width, msg.height));
  return Status::Ok();
}

}  // namespace

const char* ImageEncodingName(ImageEncoding encoding) {
  switch (encoding) {
    case ImageEncoding::kGray8:
      return "gray8";
    case ImageEncoding::kPng:
      return "png";
    case ImageEncoding::kJpeg:
      return "jpeg";
  }
  return "unknown";
}

Expected<ImageEncoding> ParseImageEncoding(std::string_view name) {
  for (const ImageEncoding e : {ImageEncoding::kGray8, ImageEncoding::kPng, ImageEncoding::kJpeg})
    if (name == ImageEncodingName(e)) return e;
  return MakeError(ErrorCode::kInvalidArgument,
                   "image encoding '" + std::string(name) + "' is not gray8, png or jpeg");
}

Status EncodeStereoPair(const cv::Mat& left_u8, const cv::Mat& right_u8, ImageEncoding encoding,
                        int jpeg_quality, palace::stereo_image_pair_t* out) {
  PALACE_RETURN_IF_ERROR(CheckInputImage("left image", left_u8));
  PALACE_RETURN_IF_ERROR(CheckInputImage("right image", right_u8));
  if (left_u8.size() != right_u8.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "left image is " + SizeText(left_u8.cols, left_u8.rows) + ", right image is " +
                         SizeText(right_u8.cols, right_u8.rows) +
                         ": a stereo pair must be of one size");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return MakeError(ErrorCode::kInvalidArgument,
                     "jpeg_quality = " + std::to_string(jpeg_quality) + " is not 1 … 100");
  out->width = left_u8.cols;
  out->height = left_u8.rows;
  out->encoding = encoding == ImageEncoding::kGray8 ? palace::stereo_image_pair_t::ENCODING_GRAY8
                  : encoding == ImageEncoding::kPng ? palace::stereo_image_pair_t::ENCODING_PNG
                                                    : palace::stereo_image_pair_t::ENCODING_JPEG;
  PALACE_RETURN_IF_ERROR(
      EncodeOne("left image", left_u8, encoding, jpeg_quality, &out->left_data, &out->left_size));
  return EncodeOne("right image", right_u8, encoding, jpeg_quality, &out->right_data,
                   &out->right_size);
}

Status DecodeStereoPair(const palace::stereo_image_pair_t& msg, cv::Mat* left, cv::Mat* right) {
  if (left == nullptr || right == nullptr)
    return MakeError(ErrorCode::kInvalidArgument, "DecodeStereoPair: an output image is null");
  if (msg.width < 1 || msg.height < 1)
    return Refuse("width x height = " + SizeText(msg.width, msg.height) +
                  " is empty (both must be positive)");
  if (Status s = io::CheckImageSize("stereo_image_pair_t: width x height", msg.width, msg.height);
      !s)
    return s;
  ImageEncoding encoding;
  switch (msg.encoding) {
    case palace::stereo_image_pair_t::ENCODING_GRAY8:
      encoding = ImageEncoding::kGray8;
      break;
    case palace::stereo_image_pair_t::ENCODING_PNG:
      encoding = ImageEncoding::kPng;
      break;
    case palace::stereo_image_pair_t::ENCODING_JPEG:
      encoding = ImageEncoding::kJpeg;
      break;
    default:
      return Refuse("encoding = " + std::to_string(msg.encoding) +
                    " is not ENCODING_GRAY8 (0), ENCODING_PNG (1) or ENCODING_JPEG (2)");
  }
  PALACE_RETURN_IF_ERROR(DecodeOne("left", msg, encoding, msg.left_size, msg.left_data, left));
  return DecodeOne("right", msg, encoding, msg.right_size, msg.right_data, right);
}

}  // namespace palace::bus
