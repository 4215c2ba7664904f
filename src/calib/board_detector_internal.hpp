// Private interface between DetectBoard and the per-board-type detectors.
//
// Each detector returns the features row-major in a COLSxROWS grid whose orientation is
// whatever the detector found (any rotation or mirror that keeps the grid's shape);
// DetectBoard then normalises the order so that it is the same across views.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/calib/board.hpp"
#include "palace/calib/board_detector.hpp"
#include "palace/core/expected.hpp"

namespace palace::calib::internal {

// Preconditions (checked by DetectBoard): image_u8 is non-empty CV_8UC1, spec is valid.
Expected<std::vector<Eigen::Vector2d>> DetectDotGrid(const cv::Mat& image_u8, const BoardSpec& spec,
                                                     const DetectorOptions& options);

Expected<std::vector<Eigen::Vector2d>> DetectChessboardCorners(const cv::Mat& image_u8,
                                                               const BoardSpec& spec);

}  // namespace palace::calib::internal
