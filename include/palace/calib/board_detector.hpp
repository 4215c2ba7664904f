// Finding a calibration board in an image: sub-pixel feature positions in feature order.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/calib/board.hpp"
#include "palace/core/expected.hpp"

namespace palace::calib {

struct BoardDetection {
  // Pixel position of every feature of the board, in the order of BoardPoints(spec); pixel
  // (0, 0) is the centre of the top-left pixel.
  std::vector<Eigen::Vector2d> points_px;
};

struct DetectorOptions {
  // Dots darker than the board (true) or lighter (false); dark dots on white is the default,
  // as on the thesis's board.
  bool dark_dots = true;
  // Chessboards whose colouring tells a half turn apart (cols + rows odd; square boards with
  // an odd side also tell quarter turns apart): order them so that the square between
  // features 0, 1, cols and cols + 1 is dark, as OpenCV does, before applying the image rule
  // of DetectBoard to whatever choice remains. Feature 0 is then the same physical corner in
  // every view whatever the board's rotation, where the image rule alone is ambiguous for a
  // board turned by about 90 degrees; a board held upside down then has feature 0 at the
  // image's bottom-right. False: the image rule alone, as for dots.
  bool chessboard_colour_order = true;
};

// Detects the board in an 8-bit single-channel image. For dots: sub-pixel intensity-weighted
// centroids, ordered into the grid. For chessboards: corners refined to sub-pixel.
// Ordering is made consistent between views of a stereo rig: feature 0 is the one nearest the
// image's top-left, rows run along image +x as far as the view allows (chessboards: see
// chessboard_colour_order, which fixes feature 0 to a physical corner first).
// Returns kNotFound (with the reason) when the whole board is not visible, kInvalidArgument
// for an empty or non-8-bit image.
Expected<BoardDetection> DetectBoard(const cv::Mat& image_u8, const BoardSpec& spec,
                                     const DetectorOptions& options = {});

}  // namespace palace::calib
