// PFM files as OpenCV images, for the tools (palace::core's PFM I/O works on plain buffers).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "palace/core/pfm.hpp"

namespace palace::tools {

// A CV_32FC1 or CV_32FC3 image to a PFM file.
inline Status WritePfmImage(const std::string& path, const cv::Mat& image) {
  if (image.depth() != CV_32F)
    return MakeError(ErrorCode::kInvalidArgument, path + ": PFM images must be 32-bit float");
  const cv::Mat c = image.isContinuous() ? image : image.clone();
  return WritePfm(path, c.ptr<float>(), c.cols, c.rows, c.channels());
}

// A PFM file as a CV_32FC1 or CV_32FC3 image.
inline Expected<cv::Mat> ReadPfmImage(const std::string& path) {
  auto pfm = ReadPfm(path);
  if (!pfm) return pfm.error();
  return cv::Mat(pfm->height, pfm->width, CV_32FC(pfm->channels), pfm->data.data()).clone();
}

}  // namespace palace::tools
