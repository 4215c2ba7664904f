// LCM event logs as palace_log reads them: its own bounded reader (bus/event_log.hpp) on
// the input as a log file's bytes, and every event's message through palace_log's decoders
// (tools/log/message_types.hpp: each type's fields walked before lcm-gen's decode, then
// flattened to CSV cells; a stereo pair's images decoded). The bytes go to a memfd, which the
// reader opens by its /proc/self/fd path: nothing touches the disk.
#include <sys/mman.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <string>

#include "fuzz_support.hpp"
#include "log/message_types.hpp"
#include "palace/bus/event_log.hpp"
#include "palace/bus/image_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::tools::log;
  using palace::bus::EventLogReader;
  using palace::bus::LogEvent;
  static const int fd = memfd_create("palace_fuzz_lcm_log", 0);
  PALACE_FUZZ_CHECK(fd >= 0);
  PALACE_FUZZ_CHECK(ftruncate(fd, 0) == 0);
  PALACE_FUZZ_CHECK(pwrite(fd, data, size, 0) == static_cast<ssize_t>(size));
  auto reader = EventLogReader::Open("/proc/self/fd/" + std::to_string(fd));
  PALACE_FUZZ_CHECK(reader.has_value());
  LogEvent event;
  for (int n = 0; n < 64 && reader->Next(&event); ++n) {
    PALACE_FUZZ_CHECK(event.data.size() <= size);
    const auto fingerprint = Fingerprint(event.data);
    if (!fingerprint) continue;
    const MessageType* type = FindMessageType(*fingerprint);
    if (type == nullptr) continue;
    ArrayShape seen;
    if (auto row = type->flatten(event.data.data(), event.data.size(), nullptr, &seen))
      (void)type->blank(seen);
    if (type->name == "stereo_image_pair_t") {
      palace::stereo_image_pair_t pair;
      cv::Mat left, right;
      if (DecodeStereoPairMessage(event.data, &pair))
        (void)palace::bus::DecodeStereoPair(pair, &left, &right);
    }
  }
  (void)reader->ProblemText();
  return 0;
}
