// The V4L2 capture's logic on what a driver reports (palace/drivers/v4l2_logic.hpp). The first
// byte picks one: a buffer's timestamp (tv_sec, tv_usec as int64, its flags, a readout of
// 0 … 1 s: palace's setting, not the driver's) made palace's time; the formats a driver offers
// (uint32 fourccs) and the one chosen; or a ring of 1 … 32 buffers and a sequence of
// dequeues (index, sequence number) and queues, as a driver, buggy or not, may return them.
#include <cstring>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "palace/drivers/v4l2_logic.hpp"

namespace {

template <typename T>
T ReadV4l2Field(const std::uint8_t* p) {  // little-endian, as the fuzzer's bytes come
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::drivers;
  if (size < 2) return 0;
  const std::uint8_t* p = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 3) {
    case 0: {
      if (n < 8 + 8 + 4 + 4) return 0;
      const auto readout =
          static_cast<palace::TimeUs>(ReadV4l2Field<std::uint32_t>(p + 20) % 1'000'001u);
      auto t = V4l2StampToUs(ReadV4l2Field<std::int64_t>(p), ReadV4l2Field<std::int64_t>(p + 8),
                             ReadV4l2Field<std::uint32_t>(p + 16), readout);
      (void)t;
      break;
    }
    case 1: {
      std::vector<std::uint32_t> offered;
      for (std::size_t i = 0; i + 4 <= n && offered.size() < 64; i += 4)
        offered.push_back(ReadV4l2Field<std::uint32_t>(p + i));
      if (auto choice = ChooseV4l2Format(std::span<const std::uint32_t>(offered))) {
        PALACE_FUZZ_CHECK(choice->format != CameraPixelFormat::kUnknown);
        (void)FourccName(choice->fourcc);
      }
      break;
    }
    default: {
      const int buffers = 1 + p[0] % 32;
      auto ring = V4l2BufferRing::Create(buffers);
      PALACE_FUZZ_CHECK(ring.has_value());
      ring->QueueAll();
      // Each step: an op byte (its low bit: dequeue or queue; the rest an index that may be
      // out of range), then for a dequeue a 4-byte sequence number.
      for (std::size_t i = 1; i < n;) {
        const std::uint8_t op = p[i++];
        const int index = (op >> 1) - 8;  // −8 … 119
        if (op & 1) {
          if (i + 4 > n) break;
          (void)ring->Dequeued(index, ReadV4l2Field<std::uint32_t>(p + i));
          i += 4;
        } else {
          (void)ring->Queued(index);
        }
        PALACE_FUZZ_CHECK(ring->queued() >= 0 && ring->queued() <= buffers);
      }
      break;
    }
  }
  return 0;
}
