// Camera sensor effects on a rendered grey image: exposure (gain) and read noise, drawn from a
// seed so the same frame is the same image on every run.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"

namespace palace::sim {

struct SensorModel {
  double exposure_gain = 1.0;   // multiplies the scene radiance; 0.25–4 covers dusk to glare
  double noise_sigma_dn = 0.0;  // Gaussian read noise, 8-bit digital numbers
};

Status ValidateSensorModel(const SensorModel& sensor);
// In place on a CV_8UC1 image; values are rounded and clipped to 0..255.
void ApplySensorModel(const SensorModel& sensor, std::uint64_t seed, cv::Mat* grey_u8);

}  // namespace palace::sim
