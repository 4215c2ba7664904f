#include "palace/calib/board_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace palace::calib {
namespace {

// ---------------------------------------------------------------------------------------------
// Synthetic views: a board rendered through a known homography (and optionally a radial
// distortion), each pixel's value the exact area fraction of what it covers (estimated by
// 8x8 supersampling wherever a pixel is not uniform), then blurred and given sensor noise.

constexpr double kPi = std::numbers::pi;

struct View {
  cv::Size size{800, 600};
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // board metres -> pixels
  double focal_px = 800.0;
  Eigen::Vector2d principal{400.0, 300.0};
  // Radial distortion on the normalised radius: undistorted = distorted * (1 + k1 r_d^2).
  double k1 = 0.0;
};

struct Look {
  double board_level = 210.0;  // board (white) grey level
  double dot_level = 40.0;     // dots / black squares
  double background_level = 90.0;
  double blur_sigma_px = 0.7;
  double noise_sigma = 2.0;
  unsigned noise_seed = 1;
};

Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// A pinhole view of the board: its centre on the given pixel, `spacing_px` apart there, the
// board first tilted about its own x and y axes and then rolled about the optical axis.
View MakeView(const BoardSpec& spec, double spacing_px, Eigen::Vector2d centre_px, double tilt_x,
              double tilt_y, double roll, cv::Size size = {800, 600}) {
  View view;
  view.size = size;
  view.principal = Eigen::Vector2d(0.5 * (size.width - 1), 0.5 * (size.height - 1));
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = k(1, 1) = view.focal_px;
  k(0, 2) = view.principal.x();
  k(1, 2) = view.principal.y();
  const double distance = view.focal_px * spec.spacing_m / spacing_px;
  const Eigen::Vector3d ray = k.inverse() * Eigen::Vector3d(centre_px.x(), centre_px.y(), 1.0);
  const Eigen::Vector3d translation = distance * ray;
  const Eigen::Matrix3d rotation = Rz(roll) * Rx(tilt_x) * Ry(tilt_y);
  const Eigen::Vector3d board_centre(0.5 * (spec.cols - 1) * spec.spacing_m,
                                     0.5 * (spec.rows - 1) * spec.spacing_m, 0.0);
  Eigen::Matrix3d rt;
  rt.col(0) = rotation.col(0);
  rt.col(1) = rotation.col(1);
  rt.col(2) = translation - rotation * board_centre;
  view.homography = k * rt;
  return view;
}

// Board-frame point seen at a distorted pixel position, or false when behind the camera.
bool PixelToBoard(const View& view, const Eigen::Matrix3d& inverse, double x, double y,
                  Eigen::Vector2d& board) {
  Eigen::Vector2d p(x, y);
  if (view.k1 != 0.0) {
    const Eigen::Vector2d d = (p - view.principal) / view.focal_px;
    p = view.principal + (p - view.principal) * (1.0 + view.k1 * d.squaredNorm());
  }
  const Eigen::Vector3d b = inverse * Eigen::Vector3d(p.x(), p.y(), 1.0);
  if (b.z() <= 0.0) return false;
  board = b.hnormalized();
  return true;
}

// 0 background, 1 board, 2 dot or black square.
int Classify(const BoardSpec& spec, const Eigen::Vector2d& b) {
  const double s = spec.spacing_m;
  // One spacing of white margin beyond the outermost dots, or beyond the outermost squares.
  const double margin = spec.type == BoardType::kDots ? s : 2.0 * s;
  if (b.x() < -margin || b.y() < -margin || b.x() > (spec.cols - 1) * s + margin ||
      b.y() > (spec.rows - 1) * s + margin) {
    return 0;
  }
  if (spec.type == BoardType::kDots) {
    const double col = std::clamp(std::round(b.x() / s), 0.0, spec.cols - 1.0);
    const double row = std::clamp(std::round(b.y() / s), 0.0, spec.rows - 1.0);
    const double radius = 0.5 * spec.dot_diameter_ratio * s;
    return std::hypot(b.x() - col * s, b.y() - row * s) < radius ? 2 : 1;
  }
  const int i = static_cast<int>(std::floor(b.x() / s));
  const int j = static_cast<int>(std::floor(b.y() / s));
  if (i < -1 || j < -1 || i > spec.cols - 1 || j > spec.rows - 1) return 1;
  return ((i + j) % 2 + 2) % 2 == 0 ? 2 : 1;
}

cv::Mat Render(const BoardSpec& spec, const View& view, const Look& look) {
  const Eigen::Matrix3d inverse = view.homography.inverse();
  const double levels[3] = {look.background_level, look.board_level, look.dot_level};
  const auto classify_at = [&](double x, double y) {
    Eigen::Vector2d b;
    return PixelToBoard(view, inverse, x, y, b) ? Classify(spec, b) : 0;
  };
  // Classes on a half-pixel lattice: a pixel whose 3x3 lattice points agree is uniform (an
  // edge cannot slip between them unnoticed except by a sliver far below 0.01 px^2).
  const int lw = 2 * view.size.width + 1;
  const int lh = 2 * view.size.height + 1;
  std::vector<int> lattice(static_cast<std::size_t>(lw * lh));
  for (int v = 0; v < lh; ++v) {
    for (int u = 0; u < lw; ++u) {
      lattice[static_cast<std::size_t>(v * lw + u)] = classify_at(0.5 * u - 0.5, 0.5 * v - 0.5);
    }
  }
  constexpr int kSuper = 8;
  cv::Mat image(view.size, CV_32F);
  for (int y = 0; y < view.size.height; ++y) {
    for (int x = 0; x < view.size.width; ++x) {
      const int first = lattice[static_cast<std::size_t>(2 * y * lw + 2 * x)];
      bool uniform = true;
      for (int dv = 0; dv <= 2 && uniform; ++dv) {
        for (int du = 0; du <= 2 && uniform; ++du) {
          uniform = lattice[static_cast<std::size_t>((2 * y + dv) * lw + 2 * x + du)] == first;
        }
      }
      double value = levels[first];
      if (!uniform) {
        double sum = 0.0;
        for (int l = 0; l < kSuper; ++l) {
          for (int k = 0; k < kSuper; ++k) {
            sum += levels[classify_at(x - 0.5 + (k + 0.5) / kSuper, y - 0.5 + (l + 0.5) / kSuper)];
          }
        }
        value = sum / (kSuper * kSuper);
      }
      image.at<float>(y, x) = static_cast<float>(value);
    }
  }
  return image;
}

cv::Mat Finish(cv::Mat image, const Look& look) {
  if (look.blur_sigma_px > 0.0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), look.blur_sigma_px, look.blur_sigma_px,
                     cv::BORDER_REFLECT);
  }
  if (look.noise_sigma > 0.0) {
    cv::Mat noise(image.size(), CV_32F);
    cv::RNG rng(look.noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, look.noise_sigma);
    image += noise;
  }
  cv::Mat image_u8;
  image.convertTo(image_u8, CV_8U);  // rounds and saturates
  return image_u8;
}

cv::Mat RenderView(const BoardSpec& spec, const View& view, const Look& look = {}) {
  return Finish(Render(spec, view, look), look);
}

// Where each feature's centre (or corner) appears: the homography, then the distortion.
std::vector<Eigen::Vector2d> TruePoints(const BoardSpec& spec, const View& view) {
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector3d& board : BoardPoints(spec)) {
    const Eigen::Vector2d undistorted =
        (view.homography * Eigen::Vector3d(board.x(), board.y(), 1.0)).hnormalized();
    Eigen::Vector2d distorted = undistorted;
    for (int i = 0; i < 50 && view.k1 != 0.0; ++i) {
      const Eigen::Vector2d d = (distorted - view.principal) / view.focal_px;
      distorted =
          view.principal + (undistorted - view.principal) / (1.0 + view.k1 * d.squaredNorm());
    }
    points.push_back(distorted);
  }
  return points;
}

// The centre of each dot's image ellipse (no distortion): what an unbiased centroid measures.
// It differs from the projected dot centre by the perspective bias.
std::vector<Eigen::Vector2d> TrueEllipseCentres(const BoardSpec& spec, const View& view) {
  const Eigen::Matrix3d inverse = view.homography.inverse();
  const double radius = 0.5 * spec.dot_diameter_ratio * spec.spacing_m;
  std::vector<Eigen::Vector2d> centres;
  for (const Eigen::Vector3d& board : BoardPoints(spec)) {
    Eigen::Matrix3d circle;
    circle << 1.0, 0.0, -board.x(), 0.0, 1.0, -board.y(), -board.x(), -board.y(),
        board.x() * board.x() + board.y() * board.y() - radius * radius;
    const Eigen::Matrix3d conic = inverse.transpose() * circle * inverse;
    centres.push_back(-conic.topLeftCorner<2, 2>().inverse() * conic.block<2, 1>(0, 2));
  }
  return centres;
}

// The centroid of each dot's image (through the homography and the distortion), by dense
// sampling: what an unbiased centroid measures, whatever the mapping.
std::vector<Eigen::Vector2d> TrueDotCentroids(const BoardSpec& spec, const View& view) {
  const Eigen::Matrix3d inverse = view.homography.inverse();
  const double radius = 0.5 * spec.dot_diameter_ratio * spec.spacing_m;
  const std::vector<Eigen::Vector2d> centres = TruePoints(spec, view);
  const std::vector<Eigen::Vector3d> board = BoardPoints(spec);
  constexpr int kSamples = 12;  // per pixel and axis
  std::vector<Eigen::Vector2d> centroids;
  for (std::size_t i = 0; i < board.size(); ++i) {
    // Bounds: the dot's radius in the image, by the longer of the two local lattice steps,
    // with room for distortion.
    const Eigen::Vector2d here =
        (view.homography * Eigen::Vector3d(board[i].x(), board[i].y(), 1.0)).hnormalized();
    const double step = std::max(
        ((view.homography * Eigen::Vector3d(board[i].x() + spec.spacing_m, board[i].y(), 1.0))
             .hnormalized() -
         here)
            .norm(),
        ((view.homography * Eigen::Vector3d(board[i].x(), board[i].y() + spec.spacing_m, 1.0))
             .hnormalized() -
         here)
            .norm());
    const double reach = 0.6 * spec.dot_diameter_ratio * step + 3.0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double count = 0.0;
    for (double y = std::floor(centres[i].y() - reach); y <= centres[i].y() + reach; y += 1.0) {
      for (double x = std::floor(centres[i].x() - reach); x <= centres[i].x() + reach; x += 1.0) {
        for (int l = 0; l < kSamples; ++l) {
          for (int k = 0; k < kSamples; ++k) {
            const double sx = x - 0.5 + (k + 0.5) / kSamples;
            const double sy = y - 0.5 + (l + 0.5) / kSamples;
            Eigen::Vector2d b;
            if (!PixelToBoard(view, inverse, sx, sy, b)) continue;
            if (std::hypot(b.x() - board[i].x(), b.y() - board[i].y()) < radius) {
              sum += Eigen::Vector2d(sx, sy);
              count += 1.0;
            }
          }
        }
      }
    }
    centroids.push_back(sum / count);
  }
  return centroids;
}

struct ErrorStats {
  double mean = 0.0;
  double max = 0.0;
};

ErrorStats Compare(const std::vector<Eigen::Vector2d>& found,
                   const std::vector<Eigen::Vector2d>& truth) {
  ErrorStats stats;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const double e = (found[i] - truth[i]).norm();
    stats.mean += e;
    stats.max = std::max(stats.max, e);
  }
  stats.mean /= static_cast<double>(found.size());
  return stats;
}

void Report(const std::string& what, const ErrorStats& stats) {
  std::cout << "[ accuracy ] " << what << ": mean " << stats.mean << " px, max " << stats.max
            << " px\n";
}

// The truth in the order DetectBoard should give when the board is rolled by a multiple of
// 90 degrees (`quarter_turns` clockwise on screen): feature 0 at the image's top-left.
std::vector<Eigen::Vector2d> Reorder(const std::vector<Eigen::Vector2d>& truth,
                                     const BoardSpec& spec, int quarter_turns) {
  std::vector<Eigen::Vector2d> out;
  const int n = spec.cols;  // square grids only for odd turns
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      int c = col;
      int r = row;
      switch (((quarter_turns % 4) + 4) % 4) {
        case 0:
          break;
        case 1:
          c = row;
          r = n - 1 - col;
          break;
        case 2:
          c = spec.cols - 1 - col;
          r = spec.rows - 1 - row;
          break;
        case 3:
          c = n - 1 - row;
          r = col;
          break;
      }
      out.push_back(truth[static_cast<std::size_t>(r * spec.cols + c)]);
    }
  }
  return out;
}

// The order convention, independently of any truth: the image's handedness, and rows along
// +x and columns along +y rather than the other way round (the 180-degree turn, or for a
// square grid any quarter turn, would do worse).
void ExpectNormalisedOrder(const std::vector<Eigen::Vector2d>& p, const BoardSpec& spec) {
  const Eigen::Vector2d u = (p[static_cast<std::size_t>(spec.cols - 1)] - p[0]).normalized();
  const Eigen::Vector2d v =
      (p[static_cast<std::size_t>((spec.rows - 1) * spec.cols)] - p[0]).normalized();
  EXPECT_GT(u.x() * v.y() - u.y() * v.x(), 0.0) << "mirrored order";
  const double score = u.x() + v.y();
  EXPECT_GT(score, 0.0) << "a 180-degree turn of the order fits the image axes better";
  if (spec.cols == spec.rows) {
    // A quarter turn of the order maps (u, v) to (v, -u) or (-v, u).
    EXPECT_GE(score, v.x() - u.y()) << "a quarter turn fits better";
    EXPECT_GE(score, u.y() - v.x()) << "a quarter turn fits better";
  }
}

BoardSpec Dots(int cols, int rows, double ratio = 0.4) {
  BoardSpec spec;
  spec.type = BoardType::kDots;
  spec.cols = cols;
  spec.rows = rows;
  spec.spacing_m = 0.05;
  spec.dot_diameter_ratio = ratio;
  return spec;
}

BoardSpec Chess(int cols, int rows) {
  BoardSpec spec;
  spec.type = BoardType::kChessboard;
  spec.cols = cols;
  spec.rows = rows;
  spec.spacing_m = 0.025;
  return spec;
}

// Detects and checks count and order against `truth`; returns the error statistics.
ErrorStats DetectAndCompare(const cv::Mat& image, const BoardSpec& spec,
                            const std::vector<Eigen::Vector2d>& truth,
                            const DetectorOptions& options = {}, bool image_rule = true) {
  const Expected<BoardDetection> found = DetectBoard(image, spec, options);
  EXPECT_TRUE(found) << found.error().message;
  if (!found) return {1e9, 1e9};
  EXPECT_EQ(found->points_px.size(), truth.size());
  if (found->points_px.size() != truth.size()) return {1e9, 1e9};
  if (image_rule) ExpectNormalisedOrder(found->points_px, spec);
  return Compare(found->points_px, truth);
}

// ---------------------------------------------------------------------------------------------
// Dot grids

TEST(DotBoardDetector, FrontoParallelIsAccurate) {
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 30.0, {400.0, 300.0}, 0.0, 0.0, 0.0);
  const ErrorStats stats = DetectAndCompare(RenderView(spec, view), spec, TruePoints(spec, view));
  Report("fronto-parallel, 12 px dots", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
}

TEST(DotBoardDetector, EightPixelDotsAreAccurate) {
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 20.0, {390.0, 310.0}, 0.0, 0.0, 3.0);
  const ErrorStats stats = DetectAndCompare(RenderView(spec, view), spec, TruePoints(spec, view));
  Report("fronto-parallel, 8 px dots", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
}

TEST(DotBoardDetector, ModerateTiltIsAccurate) {
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 28.0, {410.0, 290.0}, 25.0, -20.0, 10.0);
  const cv::Mat image = RenderView(spec, view);
  const ErrorStats stats = DetectAndCompare(image, spec, TruePoints(spec, view));
  Report("tilt 25/-20 deg, roll 10 deg (vs projected centres)", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
  const ErrorStats unbiased = DetectAndCompare(image, spec, TrueEllipseCentres(spec, view));
  Report("tilt 25/-20 deg, roll 10 deg (vs ellipse centres)", unbiased);
  EXPECT_LT(unbiased.mean, 0.05);
}

TEST(DotBoardDetector, StrongTiltIsFoundInOrder) {
  const BoardSpec spec = Dots(10, 7);
  for (const double tilt : {50.0, -50.0}) {
    SCOPED_TRACE(tilt);
    const View view = MakeView(spec, 34.0, {400.0, 300.0}, 10.0, tilt, 20.0);
    const cv::Mat image = RenderView(spec, view);
    // The projected dot centre is not the centre of the dot's image ellipse: the difference
    // (perspective bias) is corrected downstream, where the camera model is known.
    const ErrorStats stats = DetectAndCompare(image, spec, TruePoints(spec, view));
    Report("tilt 50 deg (vs projected centres)", stats);
    EXPECT_LT(stats.max, 0.5);
    const ErrorStats unbiased = DetectAndCompare(image, spec, TrueEllipseCentres(spec, view));
    Report("tilt 50 deg (vs ellipse centres)", unbiased);
    EXPECT_LT(unbiased.mean, 0.05);
    EXPECT_LT(unbiased.max, 0.15);
  }
}

TEST(DotBoardDetector, StrongTiltAboutTheDiagonal) {
  // Foreshortening along the grid's diagonal shears the image grid: a diagonal can be the
  // shortest lattice step.
  const BoardSpec spec = Dots(9, 6);
  const View view = MakeView(spec, 36.0, {400.0, 300.0}, 45.0, 40.0, 0.0);
  const cv::Mat image = RenderView(spec, view);
  const ErrorStats unbiased = DetectAndCompare(image, spec, TrueEllipseCentres(spec, view));
  Report("tilt 45/40 deg (vs ellipse centres)", unbiased);
  EXPECT_LT(unbiased.mean, 0.05);
  EXPECT_LT(unbiased.max, 0.15);
}

TEST(DotBoardDetector, BoardInTheImageCorners) {
  const BoardSpec spec = Dots(10, 7);
  // The board (with its margin) is about 220x160 px: centred 125 px from the sides it nearly
  // touches two image borders.
  for (const Eigen::Vector2d& centre :
       {Eigen::Vector2d(125.0, 95.0), Eigen::Vector2d(675.0, 95.0), Eigen::Vector2d(125.0, 505.0),
        Eigen::Vector2d(675.0, 505.0)}) {
    SCOPED_TRACE(centre.transpose());
    const View view = MakeView(spec, 20.0, centre, 0.0, 0.0, 0.0);
    const ErrorStats stats = DetectAndCompare(RenderView(spec, view), spec, TruePoints(spec, view));
    EXPECT_LT(stats.mean, 0.05);
    EXPECT_LT(stats.max, 0.15);
  }
}

TEST(DotBoardDetector, OrderIsTheSameForABoardTurnedUpsideDown) {
  const BoardSpec spec = Dots(10, 7);
  const View upright = MakeView(spec, 30.0, {400.0, 300.0}, 15.0, 10.0, 5.0);
  const View turned = MakeView(spec, 30.0, {400.0, 300.0}, 15.0, 10.0, 185.0);
  const std::vector<Eigen::Vector2d> upright_truth = TruePoints(spec, upright);
  const std::vector<Eigen::Vector2d> turned_truth = TruePoints(spec, turned);
  // Upright: physical order. Turned: the physical last dot is now at the top-left.
  const ErrorStats a = DetectAndCompare(RenderView(spec, upright), spec, upright_truth);
  const ErrorStats b =
      DetectAndCompare(RenderView(spec, turned), spec, Reorder(turned_truth, spec, 2));
  EXPECT_LT(a.max, 0.15);
  EXPECT_LT(b.max, 0.15);
}

TEST(DotBoardDetector, SquareGridQuarterTurns) {
  const BoardSpec spec = Dots(7, 7);
  // A board rolled by q quarter turns plus up to 30 degrees is reported in the order of the
  // nearest quarter turn.
  for (int q = 0; q < 4; ++q) {
    for (const double extra : {-30.0, 0.0, 25.0}) {
      const double roll = 90.0 * q + extra;
      SCOPED_TRACE(roll);
      const View view = MakeView(spec, 30.0, {400.0, 300.0}, 10.0, -15.0, roll);
      const ErrorStats stats =
          DetectAndCompare(RenderView(spec, view), spec, Reorder(TruePoints(spec, view), spec, q));
      EXPECT_LT(stats.max, 0.15);
    }
  }
}

TEST(DotBoardDetector, NonSquareGridKeepsRowsAndColumns) {
  // Rolled by 80 degrees the board's rows run nearly vertically; rows of 10 stay rows of 10.
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 26.0, {400.0, 300.0}, 0.0, 0.0, 80.0);
  const Expected<BoardDetection> found = DetectBoard(RenderView(spec, view), spec);
  ASSERT_TRUE(found) << found.error().message;
  const ErrorStats stats = Compare(found->points_px, TruePoints(spec, view));
  EXPECT_LT(stats.max, 0.15);
  // At 100 degrees the 180-degree turn is the better order.
  const View past = MakeView(spec, 26.0, {400.0, 300.0}, 0.0, 0.0, 100.0);
  const Expected<BoardDetection> found_past = DetectBoard(RenderView(spec, past), spec);
  ASSERT_TRUE(found_past) << found_past.error().message;
  EXPECT_LT(Compare(found_past->points_px, Reorder(TruePoints(spec, past), spec, 2)).max, 0.15);
}

TEST(DotBoardDetector, LightDotsOnADarkBoard) {
  const BoardSpec spec = Dots(8, 5, 0.5);
  Look look;
  look.board_level = 30.0;
  look.dot_level = 220.0;
  look.background_level = 120.0;
  const View view = MakeView(spec, 32.0, {380.0, 320.0}, -20.0, 15.0, -8.0);
  DetectorOptions options;
  options.dark_dots = false;
  const cv::Mat image = RenderView(spec, view, look);
  const ErrorStats stats = DetectAndCompare(image, spec, TrueEllipseCentres(spec, view), options);
  Report("light dots, tilt 20/15 deg (vs ellipse centres)", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
  // With the default (dark dots) the board is not found.
  EXPECT_FALSE(DetectBoard(image, spec));
}

TEST(DotBoardDetector, IlluminationGradientAndLowContrast) {
  const BoardSpec spec = Dots(10, 7);
  Look look;
  look.board_level = 150.0;
  look.dot_level = 70.0;
  const View view = MakeView(spec, 24.0, {400.0, 300.0}, 20.0, 0.0, 0.0);
  cv::Mat image = Render(spec, view, look);
  // Light falls off by 45% from left to right.
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<float>(y, x) *= static_cast<float>(1.0 - 0.45 * x / image.cols);
    }
  }
  const ErrorStats stats =
      DetectAndCompare(Finish(image, look), spec, TrueEllipseCentres(spec, view));
  Report("illumination gradient, low contrast (vs ellipse centres)", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
}

TEST(DotBoardDetector, MildRadialDistortion) {
  const BoardSpec spec = Dots(10, 7);
  View view = MakeView(spec, 62.0, {400.0, 300.0}, 10.0, 15.0, 4.0);
  view.k1 = -0.2;  // barrel: the board's corners move inwards by about 10 px
  const cv::Mat image = RenderView(spec, view);
  // Large dots through distortion and tilt: their centroids are off the projected centres by
  // up to a few tenths of a pixel.
  const ErrorStats stats = DetectAndCompare(image, spec, TruePoints(spec, view));
  Report("radial distortion k1 = -0.2, 25 px dots (vs distorted centres)", stats);
  EXPECT_LT(stats.max, 0.5);
  const ErrorStats unbiased = DetectAndCompare(image, spec, TrueDotCentroids(spec, view));
  Report("radial distortion k1 = -0.2, 25 px dots (vs true centroids)", unbiased);
  EXPECT_LT(unbiased.mean, 0.05);
  EXPECT_LT(unbiased.max, 0.15);
}

TEST(DotBoardDetector, IgnoresDotsAroundTheBoard) {
  // Dots of similar sizes scattered over a background as light as the board, from 1.5
  // spacings beyond the outermost dots.
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 25.0, {400.0, 300.0}, 15.0, 10.0, 5.0);
  Look look;
  look.background_level = 200.0;
  cv::Mat image = Render(spec, view, look);
  const Eigen::Matrix3d inverse = view.homography.inverse();
  cv::RNG rng(1);
  const double s = spec.spacing_m;
  for (int placed = 0; placed < 200;) {
    const int y = rng.uniform(10, 590), x = rng.uniform(10, 790);  // in this order on every CPU
    const cv::Point centre(x, y);
    Eigen::Vector2d b;
    ASSERT_TRUE(PixelToBoard(view, inverse, centre.x, centre.y, b));
    if (b.x() > -1.5 * s && b.y() > -1.5 * s && b.x() < (spec.cols + 0.5) * s &&
        b.y() < (spec.rows + 0.5) * s) {
      continue;
    }
    cv::circle(image, centre, rng.uniform(3, 7), cv::Scalar(40), cv::FILLED, cv::LINE_AA);
    ++placed;
  }
  const ErrorStats stats =
      DetectAndCompare(Finish(image, look), spec, TrueEllipseCentres(spec, view));
  Report("200 stray dots around the board (vs ellipse centres)", stats);
  EXPECT_LT(stats.mean, 0.05);
  EXPECT_LT(stats.max, 0.15);
}

TEST(DotBoardDetector, NotFoundWithoutABoard) {
  const BoardSpec spec = Dots(10, 7);
  cv::Mat flat(600, 800, CV_8U, cv::Scalar(128));
  cv::Mat noise(flat.size(), CV_8U);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 128.0, 20.0);
  cv::Mat scattered(600, 800, CV_8U, cv::Scalar(200));
  for (int i = 0; i < 120; ++i) {
    // One draw a statement: the order of a call's arguments is the compiler's, and differs
    // between x86-64 and aarch64 (this is x86-64's).
    const int radius = rng.uniform(3, 9), y = rng.uniform(20, 580), x = rng.uniform(20, 780);
    cv::circle(scattered, cv::Point(x, y), radius, cv::Scalar(30), cv::FILLED);
  }
  for (const cv::Mat& image : {flat, noise, scattered}) {
    const Expected<BoardDetection> found = DetectBoard(image, spec);
    ASSERT_FALSE(found);
    EXPECT_EQ(found.error().code, ErrorCode::kNotFound);
    EXPECT_NE(found.error().message.find("dots:10x7:0.05"), std::string::npos)
        << found.error().message;
  }
}

TEST(DotBoardDetector, NotFoundWhenTheBoardIsCutByTheBorder) {
  const BoardSpec spec = Dots(10, 7);
  // Spacing 20 px: the outermost dot centres are 90 px either side of the board's centre.
  for (const Eigen::Vector2d& centre :
       {Eigen::Vector2d(800.0 - 92.0, 300.0),  // last column cut in half
        Eigen::Vector2d(400.0, 55.0),          // first row outside the image
        Eigen::Vector2d(-60.0, 300.0)}) {      // most of the board outside
    SCOPED_TRACE(centre.transpose());
    const View view = MakeView(spec, 20.0, centre, 0.0, 0.0, 0.0);
    const Expected<BoardDetection> found = DetectBoard(RenderView(spec, view), spec);
    ASSERT_FALSE(found);
    EXPECT_EQ(found.error().code, ErrorCode::kNotFound) << found.error().message;
  }
}

TEST(DotBoardDetector, NotFoundForAnotherGridSize) {
  const BoardSpec spec = Dots(10, 7);
  const View view = MakeView(spec, 30.0, {400.0, 300.0}, 0.0, 0.0, 0.0);
  const cv::Mat image = RenderView(spec, view);
  for (const BoardSpec& other : {Dots(9, 7), Dots(11, 7), Dots(10, 6), Dots(10, 8)}) {
    SCOPED_TRACE(ToString(other));
    const Expected<BoardDetection> found = DetectBoard(image, other);
    ASSERT_FALSE(found);
    EXPECT_EQ(found.error().code, ErrorCode::kNotFound);
  }
  // The same grid described the other way round (rows of 7) is the same board.
  const Expected<BoardDetection> transposed = DetectBoard(image, Dots(7, 10));
  ASSERT_TRUE(transposed) << transposed.error().message;
  EXPECT_EQ(transposed->points_px.size(), 70u);
}

// ---------------------------------------------------------------------------------------------
// Input validation

TEST(DetectBoard, RejectsEmptyAndNonGreyImages) {
  const BoardSpec spec = Dots(10, 7);
  const Expected<BoardDetection> empty = DetectBoard(cv::Mat(), spec);
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos);

  const View view = MakeView(spec, 30.0, {400.0, 300.0}, 0.0, 0.0, 0.0);
  const cv::Mat grey = RenderView(spec, view);
  cv::Mat colour;
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  const Expected<BoardDetection> three = DetectBoard(colour, spec);
  ASSERT_FALSE(three);
  EXPECT_EQ(three.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(three.error().message.find("CV_8UC3"), std::string::npos) << three.error().message;

  cv::Mat wide;
  grey.convertTo(wide, CV_16U, 256.0);
  const Expected<BoardDetection> sixteen = DetectBoard(wide, spec);
  ASSERT_FALSE(sixteen);
  EXPECT_EQ(sixteen.error().code, ErrorCode::kInvalidArgument);
}

TEST(DetectBoard, RejectsAnInvalidSpec) {
  const cv::Mat image(100, 100, CV_8U, cv::Scalar(255));
  BoardSpec spec = Dots(1, 7);
  EXPECT_EQ(DetectBoard(image, spec).error().code, ErrorCode::kInvalidArgument);
  spec = Dots(10, 7);
  spec.spacing_m = 0.0;
  EXPECT_EQ(DetectBoard(image, spec).error().code, ErrorCode::kInvalidArgument);
  spec = Dots(10, 7, 1.2);
  EXPECT_EQ(DetectBoard(image, spec).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(DetectBoard(image, Chess(2, 6)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(DetectBoard(image, Dots(100000, 100000)).error().code, ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Chessboards (synthetic)

TEST(ChessboardDetector, SyntheticViewsAreAccurate) {
  const BoardSpec spec = Chess(9, 6);
  struct Case {
    double tilt_x, tilt_y, roll;
  };
  for (const Case& c : {Case{0.0, 0.0, 0.0}, Case{20.0, -25.0, 8.0}, Case{-35.0, 10.0, -12.0}}) {
    SCOPED_TRACE(c.tilt_y);
    const View view = MakeView(spec, 40.0, {400.0, 300.0}, c.tilt_x, c.tilt_y, c.roll);
    const ErrorStats stats = DetectAndCompare(RenderView(spec, view), spec, TruePoints(spec, view));
    Report("chessboard tilt " + std::to_string(c.tilt_x) + "/" + std::to_string(c.tilt_y), stats);
    EXPECT_LT(stats.mean, 0.1);
    EXPECT_LT(stats.max, 0.3);
  }
}

TEST(ChessboardDetector, ColouringFixesTheOrderWhateverTheRotation) {
  // 9x6 inner corners: 10x7 squares, so a half turn swaps the colours. The renderer's square
  // (0, 0) is black: the detected order is the physical one at any roll.
  const BoardSpec spec = Chess(9, 6);
  for (const double roll : {0.0, 85.0, 95.0, 178.0, -100.0}) {
    SCOPED_TRACE(roll);
    const View view = MakeView(spec, 40.0, {400.0, 300.0}, 10.0, 10.0, roll);
    const ErrorStats stats =
        DetectAndCompare(RenderView(spec, view), spec, TruePoints(spec, view), {}, false);
    EXPECT_LT(stats.max, 0.3);
  }
}

TEST(ChessboardDetector, ImageRuleWhenAskedOrWhenColoursAreSymmetric) {
  const View view = MakeView(Chess(9, 6), 40.0, {400.0, 300.0}, 10.0, 10.0, 178.0);
  DetectorOptions image_rule;
  image_rule.chessboard_colour_order = false;
  const ErrorStats turned =
      DetectAndCompare(RenderView(Chess(9, 6), view), Chess(9, 6),
                       Reorder(TruePoints(Chess(9, 6), view), Chess(9, 6), 2), image_rule);
  EXPECT_LT(turned.max, 0.3);
  // 9x7 inner corners (10x8 squares) look the same after a half turn: the image rule decides.
  const BoardSpec symmetric = Chess(9, 7);
  const View view2 = MakeView(symmetric, 40.0, {400.0, 300.0}, 10.0, 10.0, 178.0);
  const ErrorStats stats = DetectAndCompare(RenderView(symmetric, view2), symmetric,
                                            Reorder(TruePoints(symmetric, view2), symmetric, 2));
  EXPECT_LT(stats.max, 0.3);
}

TEST(ChessboardDetector, SquareBoardQuarterTurns) {
  // 7x7 inner corners (8x8 squares): a quarter turn swaps the colours, a half turn does not.
  // The colours pick the quarter, the image axes the half.
  const BoardSpec spec = Chess(7, 7);
  for (const double roll : {0.0, 80.0, 100.0, 178.0, 260.0}) {
    SCOPED_TRACE(roll);
    const View view = MakeView(spec, 40.0, {400.0, 300.0}, 5.0, 10.0, roll);
    const int half_turns = std::cos(roll * kPi / 180.0) < 0.0 ? 2 : 0;
    const ErrorStats stats = DetectAndCompare(
        RenderView(spec, view), spec, Reorder(TruePoints(spec, view), spec, half_turns), {}, false);
    EXPECT_LT(stats.max, 0.3);
  }
}

TEST(ChessboardDetector, NotFoundWithoutABoard) {
  const cv::Mat image(480, 640, CV_8U, cv::Scalar(128));
  const Expected<BoardDetection> found = DetectBoard(image, Chess(9, 6));
  ASSERT_FALSE(found);
  EXPECT_EQ(found.error().code, ErrorCode::kNotFound);
}

// ---------------------------------------------------------------------------------------------
// Real images: OpenCV's stereo calibration samples (9x6 inner corners, 25 mm squares).

TEST(SharedDataChessboard, AllSampleViewsAreFoundEvenlySpaced) {
  const BoardSpec spec = *ParseBoardSpec("chess:9x6:0.025");
  const std::string dir = std::string(PALACE_SHARED_DATA_DIR) + "/calib/";
  for (const int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    std::vector<Eigen::Vector2d> row_directions;
    std::vector<Eigen::Vector2d> col_directions;
    for (const char* side : {"left", "right"}) {
      const std::string path = dir + side + (n < 10 ? "0" : "") + std::to_string(n) + ".jpg";
      SCOPED_TRACE(path);
      const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(image.empty()) << "cannot read " << path;
      const Expected<BoardDetection> found = DetectBoard(image, spec);
      ASSERT_TRUE(found) << found.error().message;
      const std::vector<Eigen::Vector2d>& p = found->points_px;
      ASSERT_EQ(p.size(), 54u);
      // The image's handedness, and square (0, 0) dark as OpenCV orders these views too.
      const Eigen::Vector2d row_dir = p[8] - p[0];
      const Eigen::Vector2d col_dir = p[45] - p[0];
      EXPECT_GT(row_dir.x() * col_dir.y() - row_dir.y() * col_dir.x(), 0.0);
      const Eigen::Vector2d square00 = 0.25 * (p[0] + p[1] + p[9] + p[10]);
      const Eigen::Vector2d square10 = 0.25 * (p[1] + p[2] + p[10] + p[11]);
      EXPECT_LT(image.at<std::uint8_t>(static_cast<int>(std::lround(square00.y())),
                                       static_cast<int>(std::lround(square00.x()))),
                image.at<std::uint8_t>(static_cast<int>(std::lround(square10.y())),
                                       static_cast<int>(std::lround(square10.x()))));
      row_directions.push_back(p[8] - p[0]);
      col_directions.push_back(p[45] - p[0]);
      for (const Eigen::Vector2d& q : p) {
        EXPECT_TRUE(q.x() >= 0.0 && q.y() >= 0.0 && q.x() <= image.cols - 1.0 &&
                    q.y() <= image.rows - 1.0);
      }
      // Along a row the spacing changes only slowly (perspective and lens distortion), and
      // the row is nearly straight: a corner out of order would break both.
      for (int row = 0; row < spec.rows; ++row) {
        for (int col = 1; col + 1 < spec.cols; ++col) {
          const std::size_t i = static_cast<std::size_t>(row * spec.cols + col);
          const double before = (p[i] - p[i - 1]).norm();
          const double after = (p[i + 1] - p[i]).norm();
          EXPECT_GT(before, 10.0);
          EXPECT_NEAR(after / before, 1.0, 0.25) << "row " << row << ", col " << col;
          const Eigen::Vector2d u = (p[i] - p[i - 1]).normalized();
          const Eigen::Vector2d v = (p[i + 1] - p[i]).normalized();
          EXPECT_GT(u.dot(v), std::cos(5.0 * kPi / 180.0)) << "row " << row << ", col " << col;
        }
      }
    }
    // The two views of a pair agree on the order: feature 0 is the same physical corner.
    ASSERT_EQ(row_directions.size(), 2u);
    EXPECT_GT(row_directions[0].normalized().dot(row_directions[1].normalized()), 0.7) << n;
    EXPECT_GT(col_directions[0].normalized().dot(col_directions[1].normalized()), 0.7) << n;
  }
}

}  // namespace
}  // namespace palace::calib
