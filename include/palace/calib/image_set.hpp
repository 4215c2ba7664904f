// A stereo calibration image set on disk: the left and right files, paired, read and
// searched for the board — shared by palace_calibrate and palace_calib_compare.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "palace/calib/board_detector.hpp"
#include "palace/calib/stereo_calibration.hpp"
#include "palace/camera/image_size.hpp"
#include "palace/core/expected.hpp"

namespace palace::calib {

// Why a board was not used in each image of a view; empty when it was found.
struct ViewNotes {
  std::string left_note;
  std::string right_note;
};

// The files two shell globs name, each sorted, paired in order. Errors: a glob that matches
// nothing, or different numbers of left and right files (named in the message).
Expected<std::vector<std::pair<std::string, std::string>>> FindStereoImagePairs(
    const std::string& left_glob, const std::string& right_glob);

// Reads an image as 8-bit grey. *size is the size every image must have: set from the first
// image read (remembering its path in *size_source), checked against it afterwards.
// Errors name the file: unreadable, not an image, or of another size.
Expected<cv::Mat> ReadCalibrationImage(const std::string& path, camera::ImageSize* size,
                                       std::string* size_source);

// Detects the board in both images of a view; a board not found is recorded in the notes.
StereoView DetectStereoView(const cv::Mat& left, const cv::Mat& right, const BoardSpec& board,
                            const DetectorOptions& options, ViewNotes* notes);

}  // namespace palace::calib
