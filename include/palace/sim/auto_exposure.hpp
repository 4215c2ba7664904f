// A camera's auto-exposure: a mean-brightness controller with shutter limits.
// Each frame's mean grey level sets the next frame's exposure, as a machine-vision camera's
// firmware does, so a dim lot (thesis §4.1.2's lighting slider) is brightened until the shutter
// limit and a bright one is kept out of saturation. The gain is relative to the nominal exposure
// and applies before quantisation (StereoRenderer::SetExposureGain).
#pragma once

#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"

namespace palace::sim {

struct AutoExposureOptions {
  bool enabled = true;          // false: the gain stays initial_gain
  double target_mean_dn = 110;  // mean grey level aimed at (8-bit)
  double min_gain = 0.25;       // shutter limits, relative to nominal
  double max_gain = 8.0;
  double initial_gain = 1.0;
  double adaptation = 0.5;  // fraction of the log-brightness error corrected per frame, (0, 1]
};

Status ValidateAutoExposureOptions(const AutoExposureOptions& options);

class AutoExposure {
 public:
  static Expected<AutoExposure> Create(const AutoExposureOptions& options);
  double gain() const { return m_gain; }
  // The frame just exposed at gain(): its mean (every 4th pixel of every 4th row) sets the
  // next gain. Returns that mean.
  double Update(const cv::Mat& grey_u8);

 private:
  explicit AutoExposure(const AutoExposureOptions& options)
      : m_options(options), m_gain(options.initial_gain) {}
  AutoExposureOptions m_options;
  double m_gain = 1.0;
};

}  // namespace palace::sim
