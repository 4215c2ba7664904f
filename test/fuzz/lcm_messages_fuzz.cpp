// Every palace LCM type from hostile bytes: the first byte picks the type (lcm_types.hpp), the
// rest is decoded as palace decodes what it receives (msgs::DecodeMessage). A message that
// decodes is encoded again and that decoded again; the signed operator messages go through
// command_auth (CanonicalBytes; the verifier's replay rule on a signed copy, and its staleness
// check against a clock); a stereo pair through DecodeStereoPair.
#include <opencv2/core.hpp>
#include <type_traits>
#include <vector>

#include "fuzz_support.hpp"
#include "lcm_types.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/msgs/decode.hpp"

namespace {

using palace::mission::CommandKey;
using palace::mission::CommandVerifier;

CommandKey FuzzKey() {
  return CommandKey{0, std::vector<std::uint8_t>(32, 0x5a), "fuzz key"};
}

template <typename T>
constexpr bool kSigned =
    std::is_same_v<T, palace::mission_command_t> ||
    std::is_same_v<T, palace::mission_waypoints_t> || std::is_same_v<T, palace::autonomy_level_t> ||
    std::is_same_v<T, palace::heading_fuzzy_t>;

template <typename T>
void CheckSignedMessage(const T& m) {
  (void)palace::mission::CanonicalBytes(m);
  T copy = m;
  palace::mission::SignCommand(FuzzKey(), &copy);
  CommandVerifier replay_only;
  PALACE_FUZZ_CHECK(replay_only.AddKey(FuzzKey()).ok());
  PALACE_FUZZ_CHECK(replay_only.Verify(copy).ok());
  PALACE_FUZZ_CHECK(!replay_only.Verify(copy).ok());  // the same timestamp again: replayed
  palace::mission::VerifierOptions options;
  options.clock = [] { return std::int64_t{1'767'225'600'000'000}; };  // 2026-01-01
  CommandVerifier clocked(options);
  PALACE_FUZZ_CHECK(clocked.AddKey(FuzzKey()).ok());
  (void)clocked.Verify(copy);
  (void)clocked.Verify(m);
}

template <typename T>
void DecodeAs(const std::uint8_t* data, std::size_t size) {
  T m;
  if (!palace::msgs::DecodeMessage(data, size, &m)) return;
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  // LCM encodes a string up to its first NUL (getEncodedSize counts all of it), so the
  // re-encoding may be shorter than the input; it must decode all the same.
  const int n = m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  PALACE_FUZZ_CHECK(n > 0);
  T again;
  PALACE_FUZZ_CHECK(palace::msgs::DecodeMessage(bytes.data(), static_cast<std::size_t>(n), &again));
  if constexpr (kSigned<T>) CheckSignedMessage(m);
  if constexpr (std::is_same_v<T, palace::stereo_image_pair_t>) {
    cv::Mat left, right;
    (void)palace::bus::DecodeStereoPair(m, &left, &right);
  }
}

using DecodeFn = void (*)(const std::uint8_t*, std::size_t);
#define PALACE_FUZZ_DECODER(type) &DecodeAs<palace::type>,
constexpr DecodeFn kDecoders[] = {PALACE_FUZZ_LCM_TYPES(PALACE_FUZZ_DECODER)};
#undef PALACE_FUZZ_DECODER

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  constexpr std::size_t kTypes = sizeof(kDecoders) / sizeof(kDecoders[0]);
  kDecoders[data[0] % kTypes](data + 1, size - 1);
  return 0;
}
