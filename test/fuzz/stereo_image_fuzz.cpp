// The stereo image message (palace/bus/image_codec.hpp): the input decoded as a
// stereo_image_pair_t as palace_mission receives it (msgs::DecodeMessage), then
// DecodeStereoPair. Inputs that are not
// such a message are made into one field by field (width and height 1 … 64, the encoding, the
// rest split into the two images' data), so that the gray8/PNG/JPEG checks and decoders see
// hostile data without the fuzzer first having to find the type's hash. Decoded images must
// have the message's size.
#include <opencv2/core.hpp>

#include "fuzz_support.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/stereo_image_pair_t.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  palace::stereo_image_pair_t msg;
  if (!palace::msgs::DecodeMessage(data, size, &msg)) {
    if (size < 4) return 0;
    msg = palace::stereo_image_pair_t{};
    msg.width = 1 + data[0] % 64;
    msg.height = 1 + data[1] % 64;
    msg.encoding = static_cast<std::int8_t>(data[2] % 4);  // 3: unknown
    const std::size_t half = 3 + (size - 3) / 2;
    msg.left_data.assign(data + 3, data + half);
    msg.right_data.assign(data + half, data + size);
    msg.left_size = static_cast<std::int32_t>(msg.left_data.size());
    msg.right_size = static_cast<std::int32_t>(msg.right_data.size());
  }
  cv::Mat left, right;
  if (!palace::bus::DecodeStereoPair(msg, &left, &right)) return 0;
  PALACE_FUZZ_CHECK(left.type() == CV_8UC1 && right.type() == CV_8UC1);
  PALACE_FUZZ_CHECK(left.cols == msg.width && left.rows == msg.height);
  PALACE_FUZZ_CHECK(right.cols == msg.width && right.rows == msg.height);
  return 0;
}
