#include "palace/core/time.hpp"

#include <ctime>

namespace palace {
namespace {
TimeUs Now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<TimeUs>(ts.tv_sec) * kMicrosecondsPerSecond + ts.tv_nsec / 1000;
}
}  // namespace

TimeUs MonotonicNowUs() {
  return Now(CLOCK_MONOTONIC);
}
TimeUs WallClockNowUs() {
  return Now(CLOCK_REALTIME);
}

}  // namespace palace
