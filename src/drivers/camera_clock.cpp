#include "palace/drivers/camera_clock.hpp"

#include <cmath>
#include <string>

namespace palace::drivers {

Expected<CameraClock> CameraClock::Create(const CameraClockOptions& options) {
  if (options.drift_bins < 2 || options.drift_bins > 4096 || options.drift_bin_us <= 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "camera clock drift bins must be 2 .. 4096 of a positive length");
  if (options.window < 2 || options.window > 1 << 16)
    return MakeError(
        ErrorCode::kInvalidArgument,
        "camera clock window must be 2 .. 65536 pairs, got " + std::to_string(options.window));
  if (options.jump_us <= 0)
    return MakeError(ErrorCode::kInvalidArgument, "camera clock jump_us must be positive");
  if (!(options.max_drift_ppm >= 0) || options.min_span_us < 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "camera clock max_drift_ppm and min_span_us must be ≥ 0");
  if (options.latency_us < 0)
    return MakeError(ErrorCode::kInvalidArgument, "camera clock latency_us must be ≥ 0");
  return CameraClock(options);
}

CameraClock::CameraClock(const CameraClockOptions& options)
    : m_options(options),
      m_x_us(static_cast<std::size_t>(options.window)),
      m_d_us(static_cast<std::size_t>(options.window)),
      m_bin_x_us(static_cast<std::size_t>(options.drift_bins)),
      m_bin_d_us(static_cast<std::size_t>(options.drift_bins)) {}

void CameraClock::Reset() {
  m_head = m_count = 0;
  m_bin_head = m_bin_count = 0;
  m_x0 = m_d0 = m_slope = 0;
}

double CameraClock::offset_us() const {
  if (m_count == 0) return 0;
  const int newest = (m_head + m_options.window - 1) % m_options.window;
  return m_d0 + m_slope * (m_x_us[static_cast<std::size_t>(newest)] - m_x0);
}

TimeUs CameraClock::Map(std::uint64_t camera_ns) const {
  if (m_count == 0) return 0;
  // Camera time relative to the reference as a signed µs count (exact in a double for any
  // window shorter than a century); the absolute µs kept as an integer.
  const double x_us = static_cast<double>(static_cast<std::int64_t>(camera_ns - m_ref_ns)) * 1e-3;
  const auto camera_us = static_cast<TimeUs>(camera_ns / 1000);
  const double frac_us = static_cast<double>(camera_ns % 1000) * 1e-3;
  const double d_us = m_d0 + m_slope * (x_us - m_x0);
  return camera_us + std::llround(frac_us + d_us) - m_options.latency_us;
}

TimeUs CameraClock::Add(std::uint64_t camera_ns, TimeUs host_arrival_us) {
  const auto camera_us = static_cast<TimeUs>(camera_ns / 1000);
  if (m_count > 0) {
    const bool back = camera_ns < m_last_ns;
    const TimeUs predicted_us = Map(camera_ns) + m_options.latency_us;
    const TimeUs off_us = host_arrival_us - predicted_us;
    if (back || off_us < -m_options.jump_us || off_us > m_options.jump_us) {
      Reset();
      ++m_counts.resets;
    }
  }
  if (m_count == 0) m_ref_ns = camera_ns;
  m_last_ns = camera_ns;
  const auto i = static_cast<std::size_t>(m_head);
  m_x_us[i] = static_cast<double>(static_cast<std::int64_t>(camera_ns - m_ref_ns)) * 1e-3;
  m_d_us[i] = static_cast<double>(host_arrival_us - camera_us) -
              static_cast<double>(camera_ns % 1000) * 1e-3;
  m_head = (m_head + 1) % m_options.window;
  if (m_count < m_options.window) ++m_count;
  ++m_counts.samples;
  AddToBins(m_x_us[i], m_d_us[i]);
  Fit();
  if (m_count >= 2) {
    const double residual_us = m_d_us[i] - (m_d0 + m_slope * (m_x_us[i] - m_x0));
    m_counts.residual.Add(residual_us > 0 ? residual_us : 0.0);
  }
  return Map(camera_ns);
}

void CameraClock::AddToBins(double x_us, double d_us) {
  const int nb = m_options.drift_bins;
  const int newest = (m_bin_head + nb - 1) % nb;
  const auto bin_us = static_cast<double>(m_options.drift_bin_us);
  if (m_bin_count > 0 && x_us < m_bin_start_us + bin_us) {  // still the open bin
    if (d_us < m_bin_d_us[static_cast<std::size_t>(newest)]) {
      m_bin_x_us[static_cast<std::size_t>(newest)] = x_us;
      m_bin_d_us[static_cast<std::size_t>(newest)] = d_us;
    }
    return;
  }
  m_bin_x_us[static_cast<std::size_t>(m_bin_head)] = x_us;
  m_bin_d_us[static_cast<std::size_t>(m_bin_head)] = d_us;
  m_bin_head = (m_bin_head + 1) % nb;
  if (m_bin_count < nb) ++m_bin_count;
  m_bin_start_us = x_us;
  FitDrift();  // once a bin (the previous one is now closed)
}

// The slope between the lowest arrival of the older half of the bins and that of the newer
// half; 0 until they span min_span_us; bounded by max_drift_ppm.
void CameraClock::FitDrift() {
  const int nb = m_options.drift_bins, n = m_bin_count;
  const int oldest = (m_bin_head - n + nb) % nb;
  auto at = [&](int k) { return static_cast<std::size_t>((oldest + k) % nb); };
  m_slope = 0;
  if (n < 4 ||
      m_bin_x_us[at(n - 1)] - m_bin_x_us[at(0)] < static_cast<double>(m_options.min_span_us))
    return;
  std::size_t lo[2] = {at(0), at(n / 2)};
  for (int k = 0; k < n; ++k) {
    const std::size_t b = at(k);
    std::size_t& best = lo[k < n / 2 ? 0 : 1];
    if (m_bin_d_us[b] < m_bin_d_us[best]) best = b;
  }
  const double dx = m_bin_x_us[lo[1]] - m_bin_x_us[lo[0]];
  if (dx > 0) m_slope = (m_bin_d_us[lo[1]] - m_bin_d_us[lo[0]]) / dx;
  const double max_slope = m_options.max_drift_ppm * 1e-6;
  m_slope = m_slope > max_slope ? max_slope : (m_slope < -max_slope ? -max_slope : m_slope);
}

// The drift's line lowered until no arrival of the window lies below it.
void CameraClock::Fit() {
  const int n = m_count;
  const int oldest = (m_head - n + m_options.window) % m_options.window;
  auto at = [&](int k) { return static_cast<std::size_t>((oldest + k) % m_options.window); };
  m_x0 = m_x_us[at(n - 1)];
  m_d0 = m_d_us[at(n - 1)];
  for (int k = 0; k < n; ++k) {
    const std::size_t p = at(k);
    const double d = m_d_us[p] - m_slope * (m_x_us[p] - m_x0);
    if (d < m_d0) m_d0 = d;
  }
}

}  // namespace palace::drivers
