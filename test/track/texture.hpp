// A deterministic textured test image: uniform noise low-passed (σ px), stretched to 20–235.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace palace::track::testing {

inline cv::Mat Texture(int cols, int rows, unsigned seed, double sigma_px = 1.5) {
  cv::RNG rng(seed);
  cv::Mat noise(rows, cols, CV_32FC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma_px);
  cv::normalize(noise, noise, 20, 235, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

}  // namespace palace::track::testing
