// Time synchronisation: bounded histories of timestamped samples, interpolated at an image's
// exposure time (thesis §3.4: combining an image with attitude 0.25 s younger made the vehicle
// unstable; DESIGN.md: every message is stamped at its source event).
//
// A SampleHistory holds the newest `capacity` samples in a ring buffer allocated once, at
// construction; Add and Interpolate never allocate. Samples are indexed by their SOURCE time
// (the measurement's stamp, not the arrival), so a late delivery costs latency, not accuracy.
//
// Policy (each case counted in SampleCounters, never used silently):
//   * in order (t newer than the newest): appended; the oldest is dropped when full. A spacing
//     above max_gap_us is counted as a gap (samples missing);
//   * out of order (older than the newest, within the window): inserted in time order, so two
//     sources or a reordering link cost nothing; counted;
//   * duplicate (a stored t_us): rejected, the first kept; counted;
//   * stale (older than newest − window_us, or older than everything in a full buffer):
//     rejected; counted;
//   * invalid (Traits::IsValid false: NaN): rejected; counted.
// Interpolate(t) brackets t by the stored samples and interpolates (Traits::Interpolate:
// slerp for attitude, linear for range); it refuses a bracket wider than max_gap_us (kGap),
// and a t beyond the newest or before the oldest by more than max_extrapolation_us
// (kNotYetAvailable: retry when later samples arrive; kTooOld). Within max_extrapolation_us
// it extrapolates from the two end samples (kExtrapolated).
#pragma once

#include <cstdint>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"

namespace palace::mpe {

struct SampleHistoryOptions {
  int capacity = 256;                   // samples kept (2.56 s of 100 Hz attitude)
  TimeUs window_us = 2'000'000;         // samples older than newest − window are stale
  TimeUs max_gap_us = 50'000;           // widest bracket interpolated across
  TimeUs max_extrapolation_us = 2'000;  // furthest beyond either end a query is answered

  // capacity in [2, 1 << 20]; window_us > 0; max_gap_us > 0; max_extrapolation_us ≥ 0.
  Status Validate() const;
};

enum class SampleInsert : std::uint8_t { kAccepted, kOutOfOrder, kDuplicate, kStale, kInvalid };
enum class SampleQuery : std::uint8_t {
  kInterpolated,     // bracketed (or exactly at a sample)
  kExtrapolated,     // within max_extrapolation_us beyond an end
  kEmpty,            // no samples
  kNotYetAvailable,  // t is newer than the newest sample + max_extrapolation_us
  kTooOld,           // t is older than the oldest sample − max_extrapolation_us
  kGap,              // the bracketing samples are more than max_gap_us apart
};
const char* ToString(SampleInsert insert);
const char* ToString(SampleQuery query);
inline bool IsUsable(SampleQuery q) {
  return q == SampleQuery::kInterpolated || q == SampleQuery::kExtrapolated;
}

struct SampleCounters {
  std::int64_t accepted = 0;      // stored, in order or not
  std::int64_t out_of_order = 0;  // stored, but older than the newest at arrival
  std::int64_t duplicate = 0;     // rejected: same t_us as a stored sample
  std::int64_t stale = 0;         // rejected: older than the window
  std::int64_t invalid = 0;       // rejected: not finite (or out of the sensor's limits)
  std::int64_t gaps = 0;          // in-order arrivals more than max_gap_us after the newest
  std::int64_t refused_gap = 0;   // queries refused: bracket wider than max_gap_us
  std::int64_t refused_not_yet = 0;
  std::int64_t refused_too_old = 0;
  std::int64_t extrapolated = 0;  // queries answered by extrapolation
};

// Traits for T: static bool IsValid(const T&); static T Interpolate(const T& a, const T& b,
// double f) with f = 0 at a and 1 at b (f may leave [0, 1] by the extrapolation limit).
template <typename T, typename Traits>
class SampleHistory {
 public:
  struct Sample {
    TimeUs t_us = 0;
    T value{};
  };
  struct Result {
    SampleQuery status = SampleQuery::kEmpty;
    T value{};
    TimeUs before_t_us = 0, after_t_us = 0;  // the samples used
    bool usable() const { return IsUsable(status); }
  };

  // Precondition: options.Validate() (checked by the owner, e.g. MonocularEstimator::Create).
  explicit SampleHistory(const SampleHistoryOptions& options)
      : m_options(options), m_samples(static_cast<std::size_t>(options.capacity)) {}

  SampleInsert Add(TimeUs t_us, const T& value) {
    if (!Traits::IsValid(value)) return Count(SampleInsert::kInvalid, m_counters.invalid);
    if (m_size == 0) return Append(t_us, value);
    const TimeUs newest_t_us = At(m_size - 1).t_us;
    if (t_us > newest_t_us) {
      if (t_us - newest_t_us > m_options.max_gap_us) ++m_counters.gaps;
      return Append(t_us, value);
    }
    if (t_us < newest_t_us - m_options.window_us || (full() && t_us < At(0).t_us))
      return Count(SampleInsert::kStale, m_counters.stale);
    int i = m_size - 1;  // the last sample not newer than t
    while (i >= 0 && At(i).t_us > t_us)
      --i;
    if (i >= 0 && At(i).t_us == t_us) return Count(SampleInsert::kDuplicate, m_counters.duplicate);
    if (full()) {  // drop the oldest (not newer than t, checked above)
      DropOldest();
      --i;
    }
    for (int k = m_size; k > i + 1; --k)
      At(k) = At(k - 1);
    At(i + 1) = Sample{t_us, value};
    ++m_size;
    ++m_counters.accepted;
    ++m_counters.out_of_order;
    return SampleInsert::kOutOfOrder;
  }

  // The value at t_us (class comment). Counts refusals and extrapolations.
  Result Interpolate(TimeUs t_us) {
    Result r;
    if (m_size == 0) return r;
    const Sample& oldest = At(0);
    const Sample& newest = At(m_size - 1);
    if (t_us > newest.t_us || t_us < oldest.t_us) {
      const bool after = t_us > newest.t_us;
      const TimeUs beyond_us = after ? t_us - newest.t_us : oldest.t_us - t_us;
      if (beyond_us > m_options.max_extrapolation_us) {
        ++(after ? m_counters.refused_not_yet : m_counters.refused_too_old);
        r.status = after ? SampleQuery::kNotYetAvailable : SampleQuery::kTooOld;
        return r;
      }
      ++m_counters.extrapolated;
      r.status = SampleQuery::kExtrapolated;
      if (m_size == 1) {
        r.value = newest.value;
        r.before_t_us = r.after_t_us = newest.t_us;
        return r;
      }
      const Sample& a = after ? At(m_size - 2) : oldest;
      const Sample& b = after ? newest : At(1);
      if (b.t_us - a.t_us > m_options.max_gap_us) {  // no slope to extrapolate with: hold
        r.value = after ? b.value : a.value;
        r.before_t_us = r.after_t_us = after ? b.t_us : a.t_us;
        return r;
      }
      return Between(a, b, t_us, SampleQuery::kExtrapolated);
    }
    int lo = 0, hi = m_size - 1;  // At(lo).t ≤ t ≤ At(hi).t
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (At(mid).t_us <= t_us ? lo : hi) = mid;
    }
    const Sample& a = At(lo);
    const Sample& b = At(hi);
    if (a.t_us == t_us || b.t_us == t_us) {
      const Sample& s = a.t_us == t_us ? a : b;
      r.status = SampleQuery::kInterpolated;
      r.value = s.value;
      r.before_t_us = r.after_t_us = s.t_us;
      return r;
    }
    if (b.t_us - a.t_us > m_options.max_gap_us) {
      ++m_counters.refused_gap;
      r.status = SampleQuery::kGap;
      r.before_t_us = a.t_us;
      r.after_t_us = b.t_us;
      return r;
    }
    return Between(a, b, t_us, SampleQuery::kInterpolated);
  }

  // The newest sample whatever its time (kEmpty when none): the unsynchronised mode.
  Result Latest() const {
    Result r;
    if (m_size == 0) return r;
    const Sample& s = At(m_size - 1);
    r.status = SampleQuery::kInterpolated;
    r.value = s.value;
    r.before_t_us = r.after_t_us = s.t_us;
    return r;
  }

  void Clear() {
    m_head = 0;
    m_size = 0;
  }
  int size() const { return m_size; }
  int capacity() const { return static_cast<int>(m_samples.size()); }
  bool full() const { return m_size == capacity(); }
  // i = 0 is the oldest. Precondition: 0 ≤ i < size().
  const Sample& at(int i) const { return At(i); }
  const SampleCounters& counters() const { return m_counters; }
  const SampleHistoryOptions& options() const { return m_options; }

 private:
  Sample& At(int i) { return m_samples[static_cast<std::size_t>((m_head + i) % capacity())]; }
  const Sample& At(int i) const {
    return m_samples[static_cast<std::size_t>((m_head + i) % capacity())];
  }
  void DropOldest() {
    m_head = (m_head + 1) % capacity();
    --m_size;
  }
  SampleInsert Append(TimeUs t_us, const T& value) {
    if (full()) DropOldest();
    At(m_size) = Sample{t_us, value};
    ++m_size;
    ++m_counters.accepted;
    return SampleInsert::kAccepted;
  }
  static SampleInsert Count(SampleInsert what, std::int64_t& counter) {
    ++counter;
    return what;
  }
  static Result Between(const Sample& a, const Sample& b, TimeUs t_us, SampleQuery status) {
    Result r;
    r.status = status;
    const double f = static_cast<double>(t_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
    r.value = Traits::Interpolate(a.value, b.value, f);
    r.before_t_us = a.t_us;
    r.after_t_us = b.t_us;
    return r;
  }

  SampleHistoryOptions m_options;
  std::vector<Sample> m_samples;  // the ring, sized once
  int m_head = 0;                 // physical index of the oldest
  int m_size = 0;
  SampleCounters m_counters;
};

// Attitude: slerp of the body → inertial rotations (eq. 2.11), so yaw wraps through ±π and
// the path is the shortest rotation; returned as Euler angles (EulerFromRInertialFromBody).
struct AttitudeTraits {
  static bool IsValid(const EulerAngles& a);
  static EulerAngles Interpolate(const EulerAngles& a, const EulerAngles& b, double f);
};
// Laser range, metres: linear.
struct RangeTraits {
  static bool IsValid(double range_m);
  static double Interpolate(double a, double b, double f) { return a + f * (b - a); }
};

using AttitudeHistory = SampleHistory<EulerAngles, AttitudeTraits>;
using RangeHistory = SampleHistory<double, RangeTraits>;

}  // namespace palace::mpe
