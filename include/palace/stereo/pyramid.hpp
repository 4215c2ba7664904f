// Pyramid reduction (thesis §2.1.2, step one): each level halves the image with a 5-tap
// Gaussian (cv::pyrDown), and the camera model follows so that it still describes the pixels.
#pragma once

#include <opencv2/core.hpp>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"

namespace palace::stereo {

inline constexpr int kMaxPyramidLevel = 2;

// The image at pyramid level 0–2 (0: unchanged). Refuses empty images and other levels.
Expected<cv::Mat> PyramidReduce(const cv::Mat& image, int level);
// The same into *out (a header of image at level 0), with *scratch for level 2's intermediate:
// per-frame use, nothing allocated once they have their sizes.
Status PyramidReduce(const cv::Mat& image, int level, cv::Mat* out, cv::Mat* scratch);

// The model of the reduced image: level-L pixel x' covers original pixels 2x' … 2x' + 1, so
// x = 2x' + ½ and H' = (H − ½A)/2, V' = (V − ½A)/2 per level; size ⌈w/2⌉ × ⌈h/2⌉ (pyrDown's).
camera::CahvorModel ModelAtLevel(const camera::CahvorModel& model, int level);

}  // namespace palace::stereo
