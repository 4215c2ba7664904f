// Calibration boards: a dot grid (thesis §2.1.1, Fig. 2.1) or a chessboard.
//
// Board frame: origin at the first feature (dot centre or inner corner), x along a row,
// y along a column, z = 0 on the board's plane, metres. Features are numbered row-major:
// index = row * cols + col, so feature i sits at (col * spacing, row * spacing, 0).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::calib {

enum class BoardType { kDots, kChessboard };

struct BoardSpec {
  BoardType type = BoardType::kDots;
  int cols = 0;            // features per row (dots, or inner corners for a chessboard)
  int rows = 0;            // features per column
  double spacing_m = 0.0;  // centre-to-centre (dots) or square size (chessboard), metres
  // Dot diameter as a fraction of spacing; used by the renderer and the detector's size
  // gate and by the perspective-bias correction of dot centroids.
  double dot_diameter_ratio = 0.4;

  int feature_count() const { return cols * rows; }
};

// Parses "dots:COLSxROWS:SPACING_M" or "chess:COLSxROWS:SPACING_M" (inner corners), e.g.
// "dots:10x7:0.05". An optional fourth field gives the dot diameter in metres
// ("dots:10x7:0.05:0.02"). Errors name the part that is wrong.
Expected<BoardSpec> ParseBoardSpec(const std::string& text);

// "dots:10x7:0.05" form of a spec (the inverse of ParseBoardSpec).
std::string ToString(const BoardSpec& spec);

// The board-frame coordinates of every feature, in feature order.
std::vector<Eigen::Vector3d> BoardPoints(const BoardSpec& spec);

}  // namespace palace::calib
