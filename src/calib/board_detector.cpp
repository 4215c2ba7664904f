#include "palace/calib/board_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "board_detector_internal.hpp"

namespace palace::calib {

namespace {

Status ValidateSpec(const BoardSpec& spec) {
  const bool dots = spec.type == BoardType::kDots;
  const int min_side = dots ? 2 : 3;
  if (spec.cols < min_side || spec.rows < min_side) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "board " + ToString(spec) + ": needs at least " + std::to_string(min_side) +
                         "x" + std::to_string(min_side) + (dots ? " dots" : " inner corners"));
  }
  // As ParseBoardSpec: far beyond any printable board, and cols * rows stays an int.
  constexpr int kMaxSide = 1000;
  if (spec.cols > kMaxSide || spec.rows > kMaxSide) {
    return MakeError(ErrorCode::kInvalidArgument, "board " + ToString(spec) + ": at most " +
                                                      std::to_string(kMaxSide) + " per side");
  }
  if (!std::isfinite(spec.spacing_m) || spec.spacing_m <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "board " + ToString(spec) + ": spacing must be positive and finite");
  }
  if (dots && !(spec.dot_diameter_ratio > 0.0 && spec.dot_diameter_ratio < 1.0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "board " + ToString(spec) + ": dot diameter ratio must be in (0, 1), got " +
                         std::to_string(spec.dot_diameter_ratio));
  }
  return Status::Ok();
}

// Mean grey level of the chessboard's inner squares of the same colour as square (0, 0) (the
// one between features 0, 1, cols and cols + 1) minus that of the others: negative when
// square (0, 0) is dark. Each square is sampled at nine points inside its corner quad.
double SquareColourContrast(const cv::Mat& image, const std::vector<Eigen::Vector2d>& order,
                            int cols, int rows) {
  const auto at = [&order, cols](int col, int row) -> const Eigen::Vector2d& {
    return order[static_cast<std::size_t>(row * cols + col)];
  };
  double sum[2] = {0.0, 0.0};
  int count[2] = {0, 0};
  for (int row = 0; row + 1 < rows; ++row) {
    for (int col = 0; col + 1 < cols; ++col) {
      for (const double t : {0.3, 0.5, 0.7}) {
        for (const double s : {0.3, 0.5, 0.7}) {
          const Eigen::Vector2d p = (1.0 - t) * ((1.0 - s) * at(col, row) + s * at(col + 1, row)) +
                                    t * ((1.0 - s) * at(col, row + 1) + s * at(col + 1, row + 1));
          const int x = static_cast<int>(std::lround(p.x()));
          const int y = static_cast<int>(std::lround(p.y()));
          if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
          const int parity = (col + row) % 2;
          sum[parity] += image.at<std::uint8_t>(y, x);
          ++count[parity];
        }
      }
    }
  }
  if (count[0] == 0 || count[1] == 0) return 0.0;
  return sum[0] / count[0] - sum[1] / count[1];
}

// Below this difference of grey levels between the two square colours the colouring is not
// trusted to tell orders apart.
constexpr double kMinSquareContrast = 8.0;

struct OrderCandidate {
  std::vector<Eigen::Vector2d> points;
  bool image_handed = false;  // x-to-y of the board turns as the image's does
  double axis_score = 0.0;    // how well rows follow image +x and columns image +y
  int colour = 0;             // -1: square (0, 0) dark, +1: light, 0: unknown
};

// Re-indexes a row-major cols x rows grid into the order every view agrees on.
//
// A detector's order is arbitrary up to the grid's symmetries: the 180-degree rotation, the
// two mirrors and, for a square grid, transposes. The board is seen from its printed side, so
// its x (along a row) and y (along a column) axes appear with the image's own handedness
// (x to y turning clockwise on screen); of the orders with that handedness the one whose rows
// point most nearly along image +x and columns along image +y is chosen. Feature 0 is then
// the corner nearest the image's top-left, and two views of a stereo rig agree unless the
// board is rotated by nearly 45 degrees (square grid) or 90 degrees (other grids), where the
// choice is ambiguous by nature. Chessboards whose colouring breaks the symmetry first keep
// only the orders with a dark square (0, 0) (see DetectorOptions::chessboard_colour_order).
std::vector<Eigen::Vector2d> NormaliseOrder(const cv::Mat& image,
                                            const std::vector<Eigen::Vector2d>& points,
                                            const BoardSpec& spec, const DetectorOptions& options) {
  const int cols = spec.cols;
  const int rows = spec.rows;
  const bool use_colour = spec.type == BoardType::kChessboard && options.chessboard_colour_order;
  const auto at = [&points, cols](int col, int row) -> const Eigen::Vector2d& {
    return points[static_cast<std::size_t>(row * cols + col)];
  };
  std::vector<OrderCandidate> candidates;
  for (int transpose = 0; transpose < (cols == rows ? 2 : 1); ++transpose) {
    for (int flip_col = 0; flip_col < 2; ++flip_col) {
      for (int flip_row = 0; flip_row < 2; ++flip_row) {
        OrderCandidate candidate;
        std::vector<Eigen::Vector2d>& order = candidate.points;
        order.reserve(points.size());
        for (int row = 0; row < rows; ++row) {
          for (int col = 0; col < cols; ++col) {
            int u = transpose != 0 ? row : col;
            int v = transpose != 0 ? col : row;
            if (flip_col != 0) u = cols - 1 - u;
            if (flip_row != 0) v = rows - 1 - v;
            order.push_back(at(u, v));
          }
        }
        // Mean row and column directions: robust to perspective and to a noisy corner.
        Eigen::Vector2d along_row = Eigen::Vector2d::Zero();
        for (int row = 0; row < rows; ++row) {
          along_row += order[static_cast<std::size_t>(row * cols + cols - 1)] -
                       order[static_cast<std::size_t>(row * cols)];
        }
        Eigen::Vector2d along_col = Eigen::Vector2d::Zero();
        for (int col = 0; col < cols; ++col) {
          along_col += order[static_cast<std::size_t>((rows - 1) * cols + col)] -
                       order[static_cast<std::size_t>(col)];
        }
        if (along_row.norm() == 0.0 || along_col.norm() == 0.0) continue;
        along_row.normalize();
        along_col.normalize();
        candidate.image_handed =
            along_row.x() * along_col.y() - along_row.y() * along_col.x() > 0.0;
        candidate.axis_score = along_row.x() + along_col.y();
        if (use_colour) {
          const double contrast = SquareColourContrast(image, order, cols, rows);
          if (std::abs(contrast) >= kMinSquareContrast) candidate.colour = contrast < 0.0 ? -1 : 1;
        }
        candidates.push_back(std::move(candidate));
      }
    }
  }
  if (candidates.empty()) return points;

  // Preferences in turn: the image's handedness, then (where the colours tell the candidates
  // apart) a dark square (0, 0), then the axis score.
  const bool any_handed = std::any_of(candidates.begin(), candidates.end(),
                                      [](const OrderCandidate& c) { return c.image_handed; });
  const auto eligible = [any_handed](const OrderCandidate& c) {
    return c.image_handed || !any_handed;
  };
  bool any_dark = false;
  bool any_light = false;
  for (const OrderCandidate& c : candidates) {
    if (!eligible(c)) continue;
    any_dark = any_dark || c.colour < 0;
    any_light = any_light || c.colour > 0;
  }
  const bool colour_decides = any_dark && any_light;
  const OrderCandidate* best = nullptr;
  for (const OrderCandidate& c : candidates) {
    if (!eligible(c) || (colour_decides && c.colour >= 0)) continue;
    if (best == nullptr || c.axis_score > best->axis_score) best = &c;
  }
  return best != nullptr ? best->points : points;
}

}  // namespace

Expected<BoardDetection> DetectBoard(const cv::Mat& image_u8, const BoardSpec& spec,
                                     const DetectorOptions& options) {
  if (image_u8.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "DetectBoard: the image is empty");
  }
  if (image_u8.type() != CV_8UC1) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DetectBoard: expected an 8-bit single-channel image (CV_8UC1), got " +
                         cv::typeToString(image_u8.type()));
  }
  PALACE_RETURN_IF_ERROR(ValidateSpec(spec));

  try {
    Expected<std::vector<Eigen::Vector2d>> found =
        spec.type == BoardType::kDots ? internal::DetectDotGrid(image_u8, spec, options)
                                      : internal::DetectChessboardCorners(image_u8, spec);
    if (!found) return found.error().WithContext("board " + ToString(spec));
    if (found->size() != static_cast<std::size_t>(spec.feature_count())) {
      return MakeError(ErrorCode::kNotFound,
                       "board " + ToString(spec) + ": found " + std::to_string(found->size()) +
                           " of " + std::to_string(spec.feature_count()) + " features");
    }
    BoardDetection detection;
    detection.points_px = NormaliseOrder(image_u8, *found, spec, options);
    return detection;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kNumericalFailure,
                     "board " + ToString(spec) + ": OpenCV failed: " + e.what());
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kNumericalFailure,
                     "board " + ToString(spec) + ": detection failed: " + e.what());
  }
}

}  // namespace palace::calib
