// A camera's own clock mapped to the host's (CLOCK_MONOTONIC, palace's clock of every onboard
// stamp; core/time.hpp).
//
// A GigE Vision or USB3 Vision camera stamps each frame on its own counter (here in ns, the
// tick frequency already applied), latched at the start of exposure; the host sees the frame
// only when its last packet arrives, later by the exposure, the readout, the transfer and the
// host's scheduling. That delay is never negative and varies from frame to frame, so the host
// arrival stamps lie above the line host = camera + offset(camera): the mapping is the lower
// envelope of the (camera, host arrival) pairs, not their mean.
//
// Two time scales. The offset comes from the newest `window` arrivals (64 by default, 6.4 s at
// 10 Hz): the line through the drift lowered until none of them lies below it, so that it
// follows the host's present smallest delay. The drift (ppm of the camera clock against the
// host's) comes from minutes: the lowest arrival of each `drift_bin_us` (5 s) is kept for the
// last `drift_bins` (24: two minutes), and the slope between the lowest of the older half and
// the lowest of the newer half is the drift — half the baseline apart, so 1 ms of wander in
// the smallest delay is 17 ppm at two minutes, not 200 ppm at ten seconds (a loaded host's
// smallest delay does wander by ms; a fit over one short window followed it, and a lower
// convex hull's edges, joining neighbouring samples, followed the jitter itself). It is
// bounded by max_drift_ppm and 0 until the bins span min_span_us.
// A stamp maps to camera + offset + drift × (camera − newest) − latency_us, latency_us being
// the part of the smallest delay the envelope cannot see (the transfer of the fastest frame;
// 0 unless known). The arrivals' residuals above the line are the delay's jitter, reported.
// A camera whose clock restarts (a reconnect, a reset) is detected as a jump against the fit
// and starts the estimate afresh, counted.
#pragma once

#include <cstdint>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"

namespace palace::drivers {

struct CameraClockOptions {
  int window = 64;                  // newest arrivals the offset is taken from (≥ 2)
  std::int64_t jump_us = 500'000;   // an arrival this far off the fit: the camera clock reset
  TimeUs latency_us = 0;            // known smallest delay (transfer) subtracted from stamps
  TimeUs drift_bin_us = 5'000'000;  // the drift's baseline: the lowest arrival of each bin ...
  int drift_bins = 24;              // ... for this many bins (≥ 2)
  double max_drift_ppm = 100;       // drift estimates bounded (camera crystals: ±50, ±100 worst)
  TimeUs min_span_us = 20'000'000;  // drift taken as 0 until the bins span this long
};

// Running statistics of a quantity in µs: count, mean, max, and the last value.
struct RunningStatsUs {
  long count = 0;
  double sum_us = 0;
  double max_us = 0;
  void Add(double v_us) {
    sum_us += v_us;
    if (count == 0 || v_us > max_us) max_us = v_us;
    ++count;
  }
  double mean_us() const { return count ? sum_us / static_cast<double>(count) : 0.0; }
};

struct CameraClockCounts {
  long samples = 0;  // pairs added
  long resets = 0;   // camera clock jumps (restarted estimates)
  // Arrival above the envelope, per pair once the estimate had ≥ 2 samples: the transport
  // delay's jitter, and the bound of how far an arrival stamp alone would be off.
  RunningStatsUs residual;
};

class CameraClock {
 public:
  static Expected<CameraClock> Create(const CameraClockOptions& options);

  // Adds a frame's camera stamp (ns, the camera's clock) and its host arrival (µs, host
  // clock), refits, and returns the frame's exposure stamp on the host clock. The first pair
  // maps with the arrival's own offset (less latency_us). Camera stamps going back, or an
  // arrival more than jump_us off the fit, restart the estimate (counted).
  TimeUs Add(std::uint64_t camera_ns, TimeUs host_arrival_us);
  // Maps a camera stamp with the current fit; 0 before any pair.
  TimeUs Map(std::uint64_t camera_ns) const;
  void Reset();

  // host − camera (µs) at the newest sample, and the drift of the camera clock in ppm (host
  // seconds per camera second, less one, × 10⁶); 0 with fewer than two samples.
  double offset_us() const;
  double drift_ppm() const { return m_slope * 1e6; }
  int size() const { return m_count; }
  const CameraClockCounts& counts() const { return m_counts; }

 private:
  explicit CameraClock(const CameraClockOptions& options);
  void AddToBins(double x_us, double d_us);
  void FitDrift();
  void Fit();
  CameraClockOptions m_options;
  // Ring of samples: camera time (µs, relative to m_ref_ns) and host − camera (µs).
  std::vector<double> m_x_us, m_d_us;
  int m_head = 0, m_count = 0;
  // Ring of bins: each one's lowest sample; the newest is still open.
  std::vector<double> m_bin_x_us, m_bin_d_us;
  int m_bin_head = 0, m_bin_count = 0;
  double m_bin_start_us = 0;
  std::uint64_t m_ref_ns = 0, m_last_ns = 0;
  // The fit: d(x) = m_d0 + m_slope × (x − m_x0).
  double m_x0 = 0, m_d0 = 0, m_slope = 0;
  CameraClockCounts m_counts;
};

}  // namespace palace::drivers
