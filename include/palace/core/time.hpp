// Time in palace: int64 microseconds.
//
// Onboard, timestamps come from a monotonic clock and are taken at the source event (exposure,
// measurement), never at send time (thesis §3.4: a 0.25 s attitude-to-image delay made the
// original system unstable). In simulation the same type carries simulation time.
#pragma once

#include <chrono>
#include <cstdint>

namespace palace {

// Microseconds since an epoch that depends on the clock (boot for MonotonicNowUs()).
using TimeUs = std::int64_t;

inline constexpr TimeUs kMicrosecondsPerSecond = 1'000'000;

// Seconds to microseconds, rounded to nearest.
constexpr TimeUs SecondsToUs(double t_s) {
  return static_cast<TimeUs>(t_s * 1e6 + (t_s >= 0 ? 0.5 : -0.5));
}
constexpr double UsToSeconds(TimeUs t_us) {
  return static_cast<double>(t_us) * 1e-6;
}

// Now on CLOCK_MONOTONIC, in microseconds. Never jumps; the clock of every onboard timestamp.
TimeUs MonotonicNowUs();

// Now on CLOCK_REALTIME (Unix epoch), in microseconds: for log file names only.
TimeUs WallClockNowUs();

// Milliseconds elapsed on the steady clock since t0: stage timings and benchmarks.
inline double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace palace
