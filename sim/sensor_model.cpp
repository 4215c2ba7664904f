#include "palace/sim/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "deterministic_random.hpp"

namespace palace::sim {

Status ValidateSensorModel(const SensorModel& sensor) {
  if (!(sensor.exposure_gain >= 0.05 && sensor.exposure_gain <= 20.0))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "sensor: exposure gain must be in [0.05, 20], got " + std::to_string(sensor.exposure_gain));
  if (!(sensor.noise_sigma_dn >= 0.0 && sensor.noise_sigma_dn <= 64.0))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "sensor: noise sigma must be in [0, 64] DN, got " + std::to_string(sensor.noise_sigma_dn));
  return Status::Ok();
}

void ApplySensorModel(const SensorModel& sensor, std::uint64_t seed, cv::Mat* grey_u8) {
  if (sensor.exposure_gain == 1.0 && sensor.noise_sigma_dn == 0.0) return;
  internal::DeterministicRandom random(internal::MixSeed(seed, 0));
  for (int y = 0; y < grey_u8->rows; ++y) {
    unsigned char* row = grey_u8->ptr<unsigned char>(y);
    for (int x = 0; x < grey_u8->cols; ++x) {
      double v = sensor.exposure_gain * row[x];
      if (sensor.noise_sigma_dn > 0) v += sensor.noise_sigma_dn * random.Normal();
      row[x] = static_cast<unsigned char>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

}  // namespace palace::sim
