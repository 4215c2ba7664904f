// Synthetic stereo calibration images with exact ground truth.
//
// Regression data for the board detector and the stereo calibration (thesis §2.1.1): a known
// rig, board poses that put the board at different distances and angles and in every region
// of the images (step 1 needs views near the corners so that the distortion is observable),
// and a renderer that images the board through a CAHVOR model. The truth of a view is the
// model's projection of each feature's board point (ProjectBoardFeatures), so a detector or a
// calibration is measured against the model itself, not against another estimate.
//
// Rendering is ray casting: every sub-sample of a pixel is unprojected through the model and
// intersected with the board plane, where the pattern is evaluated analytically. The
// unprojected rays depend on the model only, so BoardRenderer computes them once and each
// image then costs one plane intersection per sub-sample.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/calib/board.hpp"
#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::calib {

// A stereo pair, both models in the rig frame (the left camera's camera frame: left C = 0).
struct SyntheticRig {
  camera::CahvorModel left;
  camera::CahvorModel right;
};

// 640×480 cameras with slightly different intrinsics (left fx, fy = 520, 519 px; right 523,
// 522.5 px), principal points a few pixels off centre, mild barrel distortion (R = 0, −0.10,
// 0.02, O = A) and the right camera 0.30 m along the left camera's +x, turned by under a
// degree (toe-in 0.6°, 0.3° about x, 0.2° roll) so that the extrinsic rotation is not
// trivially the identity.
SyntheticRig DefaultSyntheticRig();

struct BoardRenderOptions {
  int supersample = 3;           // sub-samples per pixel along each axis, 1 to 16
  double blur_sigma_px = 0.6;    // Gaussian optics blur; 0 = none
  double noise_sigma_dn = 2.0;   // additive Gaussian sensor noise; 0 = none
  std::uint32_t seed = 1;        // of the noise (std::mt19937)
  double board_dn = 230.0;       // white board
  double dot_dn = 25.0;          // dots and black squares
  double background_dn = 110.0;  // mean grey level outside the board
  // Amplitude of the smooth texture added to the background, so that it is not a flat field
  // a detector could exploit; it varies over tens of pixels, far wider than a dot.
  double background_texture_dn = 12.0;
  // White margin around the pattern, in spacings: beyond the outermost dot centres for a dot
  // board, beyond the outer edges of the outermost squares for a chessboard.
  double margin_spacings = 1.0;
};

// Board-frame rectangle covered by the physical board (pattern plus margin), metres:
// x in [min.x, max.x], y in [min.y, max.y], z = 0.
struct BoardExtent {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};
BoardExtent BoardExtentOf(const BoardSpec& spec, double margin_spacings);

// Renders boards through one camera model. The pattern: for dots, a dark disc of diameter
// dot_diameter_ratio × spacing centred on every feature; for a chessboard, squares of side
// spacing with the inner corners on the features, the outermost (top-left) square dark, as
// OpenCV's pattern; both on a white board extended by the margin. Pixel (0, 0) is the centre
// of the top-left pixel; pixel (x, y) averages the sub-samples at
// (x + (i + 0.5)/s − 0.5, y + (j + 0.5)/s − 0.5), i, j = 0 … s−1, before blur and noise.
class BoardRenderer {
 public:
  // Unprojects every sub-sample of the model's image (about 0.4 s for 640×480 at s = 3 on one
  // core; rows are shared out over cv::parallel_for_). Errors (kInvalidArgument): an invalid model,
  // an unknown image size, supersample outside 1 … 16.
  static Expected<BoardRenderer> Create(const camera::CahvorModel& model, int supersample = 3);

  // An 8-bit single-channel image of the model's size showing the board at
  // T_frame_from_board (board frame → the model's frame). Deterministic: the same inputs
  // give the same image on every run. Errors (kInvalidArgument): options.supersample differs
  // from the renderer's, a board spec or option out of its domain.
  Expected<cv::Mat> Render(const RigidTransform& T_frame_from_board, const BoardSpec& spec,
                           const BoardRenderOptions& options = {}) const;

  const camera::CahvorModel& model() const { return m_model; }
  int supersample() const { return m_supersample; }

 private:
  BoardRenderer() = default;

  camera::CahvorModel m_model;
  int m_supersample = 1;
  int m_width = 0;
  int m_height = 0;
  // Orthonormal camera basis in the model's frame: x̂ ⟂ A along H, ŷ = Â × x̂, Â.
  Eigen::Matrix3d m_basis = Eigen::Matrix3d::Identity();
  // Per sub-sample, pixel-major (pixel (x, y)'s s² samples are contiguous, row-major inside):
  // the ray direction as (u, v) with direction ∝ u x̂ + v ŷ + Â (NaN where the model has no
  // ray). Floats: their rounding moves a ray by under 1e-4 px.
  std::vector<float> m_uv;
  // Per pixel, row-major: the background texture in [-127, 127].
  std::vector<std::int8_t> m_texture;
};

// One image without a reusable renderer: BoardRenderer::Create + Render. Prefer
// BoardRenderer for more than one image of a model, since the unprojection dominates.
// Returns an empty cv::Mat on any error (the errors of Create and Render).
cv::Mat RenderBoardImage(const camera::CahvorModel& model, const RigidTransform& T_frame_from_board,
                         const BoardSpec& spec, const BoardRenderOptions& options = {});

// The true pixel of every feature (dot centre or inner corner), in feature order: the model's
// projection of the feature's board point. NaN for a feature the model cannot project.
std::vector<Eigen::Vector2d> ProjectBoardFeatures(const camera::CahvorModel& model,
                                                  const RigidTransform& T_frame_from_board,
                                                  const BoardSpec& spec);

// Whether the board at T_left_from_board (rig frame) shows wholly in both images: every
// feature and the board's outline (with margin_spacings of margin, sampled along its edges,
// which distortion bends) projects at least min_inside_px inside each image, the board faces
// both cameras at no more than 60° from its normal, and its rows run along image +x and its
// columns along image +y within 40° in both images (so feature 0 is at the top left and the
// ordering is unambiguous).
bool BoardFitsBothImages(const SyntheticRig& rig, const BoardSpec& spec,
                         const RigidTransform& T_left_from_board, double margin_spacings = 1.0,
                         double min_inside_px = 8.0);

// count poses T_left_from_board (rig frame) of a board that fits both images
// (BoardFitsBothImages with the default margin and 8 px), cycling through target regions of
// the images: the four corners, the centre, then the four edge midpoints. The board fills
// about 25–60% of the image width (less for corners, where the stereo disparity leaves less
// room), is tilted by 20–50° about an axis of any direction in its plane (oblique views, as in
// thesis Fig. 2.2, are what separate focal length from distance: with 20 views of a 10×7
// board and 0.2 px noise, tilts of 0–40° leave σ(fx) ≈ 0.55 px, 20–50° ≈ 0.37 px) and turned
// by up to ±20° about its normal. Corner and edge views push the board as far towards the target
// as both images allow. Deterministic for a seed. Returns fewer poses (possibly none) only
// when the board cannot be fitted into both images at all (a board too large for the rig);
// callers check size().
std::vector<RigidTransform> GenerateBoardPoses(const SyntheticRig& rig, const BoardSpec& spec,
                                               int count, std::uint32_t seed);

// Up to four poses (one per image corner, thesis §2.1.1 step 1) that put the whole board,
// with its margin, well into a corner of this one camera's image: views that only this
// camera sees, which constrain its distortion where stereo views cannot reach (with a
// baseline, a board fully visible in both images never gets near the outer corners).
// Poses are in the model's frame. Fewer than four where the board cannot fit.
std::vector<RigidTransform> GenerateCornerPoses(const camera::CahvorModel& model,
                                                const BoardSpec& spec, std::uint32_t seed);

}  // namespace palace::calib
