#include "palace/sim/auto_exposure.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "format_number.hpp"

namespace palace::sim {

Status ValidateAutoExposureOptions(const AutoExposureOptions& o) {
  auto bad = [](const std::string& what) {
    return Status(MakeError(ErrorCode::kInvalidArgument, "auto-exposure: " + what));
  };
  if (!(o.target_mean_dn >= 10 && o.target_mean_dn <= 245))
    return bad("target mean must be in [10, 245] DN, got " +
               internal::FormatNumber(o.target_mean_dn));
  if (!(o.min_gain >= 0.05 && o.min_gain <= o.max_gain && o.max_gain <= 20.0))
    return bad("gain limits must satisfy 0.05 <= min <= max <= 20, got " +
               internal::FormatNumber(o.min_gain) + " .. " + internal::FormatNumber(o.max_gain));
  if (!(o.initial_gain >= o.min_gain && o.initial_gain <= o.max_gain))
    return bad("initial gain " + internal::FormatNumber(o.initial_gain) +
               " is outside the gain limits");
  if (!(o.adaptation > 0.0 && o.adaptation <= 1.0))
    return bad("adaptation must be in (0, 1], got " + internal::FormatNumber(o.adaptation));
  return Status::Ok();
}

Expected<AutoExposure> AutoExposure::Create(const AutoExposureOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateAutoExposureOptions(options));
  return AutoExposure(options);
}

double AutoExposure::Update(const cv::Mat& grey_u8) {
  double sum = 0;
  long long n = 0;
  for (int y = 0; y < grey_u8.rows; y += 4) {
    const unsigned char* row = grey_u8.ptr<unsigned char>(y);
    for (int x = 0; x < grey_u8.cols; x += 4) {
      sum += row[x];
      ++n;
    }
  }
  const double mean = n > 0 ? sum / static_cast<double>(n) : 0.0;
  if (!m_options.enabled) return mean;
  // Multiplicative (the image scales with exposure until it clips); a black frame counts as
  // 1 DN so that the step stays finite, and the limits bound it.
  const double ratio = m_options.target_mean_dn / std::max(mean, 1.0);
  m_gain = std::clamp(m_gain * std::pow(ratio, m_options.adaptation), m_options.min_gain,
                      m_options.max_gain);
  return mean;
}

}  // namespace palace::sim
