// The images of a stereo_image_pair_t (lcmtypes/palace/stereo_image_pair_t.lcm): both 8-bit
// grey images of one exposure, raw (gray8), PNG (lossless) or JPEG (lossy), into and out of
// the message. docs/messages.md ("Images and loss") has the sizes and times over udpm.
//
// Decoding takes the message as hostile: it arrives from the network, and LCM checks only that
// the bytes parse as the type. Every field is checked against the others and against palace's
// image limits (camera/image_size.hpp) before anything is allocated or decoded, and every
// refusal is an Error naming the field and what is wrong with it.
#pragma once

#include <opencv2/core.hpp>
#include <string_view>

#include "palace/core/expected.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace palace::bus {

// How both images of a pair are stored (stereo_image_pair_t::ENCODING_*).
enum class ImageEncoding {
  kGray8,  // raw, row-major, width × height bytes per image
  kPng,    // lossless
  kJpeg,   // lossy, at a quality of 1 … 100
};

// "gray8", "png", "jpeg".
const char* ImageEncodingName(ImageEncoding encoding);
// The inverse of ImageEncodingName; any other name is an error that quotes it.
Expected<ImageEncoding> ParseImageEncoding(std::string_view name);

// Fills width, height, encoding, left/right_size and left/right_data of `out` from two
// CV_8UC1 images of the same, non-empty size within palace's image limits. jpeg_quality must
// be 1 … 100 whatever the encoding (so that a bad setting is caught before JPEG is chosen);
// JPEG uses it, the others ignore it. utime, seq and the camera ids are the caller's: they
// are left as they are. The data vectors are reused: encoding pairs of the same size into the
// same message allocates nothing more for gray8 and, once the vectors have grown to the
// largest compressed size seen, nothing for PNG (OpenCV's JPEG encoder keeps a small buffer
// of its own per call). On an error `out`'s image fields are unspecified.
Status EncodeStereoPair(const cv::Mat& left_u8, const cv::Mat& right_u8, ImageEncoding encoding,
                        int jpeg_quality, palace::stereo_image_pair_t* out);

// Decodes both images of `msg` into CV_8UC1 images of msg.width × msg.height (reusing their
// buffers when they already have that size and type). Refused, with the field named:
// width/height not positive or beyond the limits; left/right_size negative or not the size
// of left/right_data; an unknown encoding; gray8 data that is not width × height bytes; PNG
// or JPEG data whose header is cut short, corrupt, not 8-bit single-channel grey or of
// another size than width × height, a stream without its end (IEND, EOI), or a raster the
// decoder rejects. A JPEG whose scan data is corrupted past its header still decodes
// (libjpeg fills what it cannot read); only the lossless encodings are bit-exact. On an error
// *left and *right are unspecified.
Status DecodeStereoPair(const palace::stereo_image_pair_t& msg, cv::Mat* left, cv::Mat* right);

}  // namespace palace::bus
