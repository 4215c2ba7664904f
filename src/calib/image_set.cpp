#include "palace/calib/image_set.hpp"

#include <glob.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "palace/io/image_file.hpp"

namespace palace::calib {
namespace {

std::vector<std::string> Glob(const std::string& pattern) {
  glob_t g{};
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i)
      out.emplace_back(g.gl_pathv[i]);
  }
  globfree(&g);
  std::sort(out.begin(), out.end());
  return out;
}

std::string SizeText(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Expected<std::vector<std::pair<std::string, std::string>>> FindStereoImagePairs(
    const std::string& left_glob, const std::string& right_glob) {
  const auto left = Glob(left_glob);
  const auto right = Glob(right_glob);
  if (left.empty()) {
    return MakeError(ErrorCode::kNotFound, "--left '" + left_glob + "' matches no file");
  }
  if (right.empty()) {
    return MakeError(ErrorCode::kNotFound, "--right '" + right_glob + "' matches no file");
  }
  if (left.size() != right.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "mismatched image sets: " + std::to_string(left.size()) + " left images but " +
                         std::to_string(right.size()) + " right images");
  }
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < left.size(); ++i)
    pairs.emplace_back(left[i], right[i]);
  return pairs;
}

Expected<cv::Mat> ReadCalibrationImage(const std::string& path, camera::ImageSize* size,
                                       std::string* size_source) {
  auto read = io::ReadImage(path, io::ImageColour::kGrey);
  if (!read) return read.error();
  cv::Mat image = std::move(*read);
  if (!size->known()) {
    *size = {image.cols, image.rows};
    *size_source = path;
  } else if (image.cols != size->width_px || image.rows != size->height_px) {
    return MakeError(ErrorCode::kInvalidArgument, path + ": " + SizeText(image.cols, image.rows) +
                                                      " pixels, but " + *size_source + " is " +
                                                      SizeText(size->width_px, size->height_px) +
                                                      ": all images must have one size");
  }
  return image;
}

StereoView DetectStereoView(const cv::Mat& left, const cv::Mat& right, const BoardSpec& board,
                            const DetectorOptions& options, ViewNotes* notes) {
  StereoView view;
  for (int side = 0; side < 2; ++side) {
    auto detection = DetectBoard(side == 0 ? left : right, board, options);
    if (detection) {
      (side == 0 ? view.left_px : view.right_px) = std::move(detection->points_px);
    } else {
      (side == 0 ? notes->left_note : notes->right_note) = detection.error().message;
    }
  }
  return view;
}

}  // namespace palace::calib
