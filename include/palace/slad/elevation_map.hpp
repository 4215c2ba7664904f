// The elevation map of SLAD (thesis §2.1.3, first step): the range map's points, turned by the
// attitude into a gravity-aligned frame, resampled onto a regular square N×N grid.
//
// Frames (docs/conventions.md): points arrive in the rig frame (the left camera's frame), go to
// the body by eq. 2.9 (camera pitch θc) and to the "level" frame by eq. 2.11 (roll, pitch, yaw):
// NED axes, origin at the left camera centre, so elevation = −down is height relative to the
// camera. Grid row 0 is the northern edge and column 0 the western, as the simulator's truth
// grid; cell (r, c) is centred at n = north_max − (r + ½)·cell, e = east_min + (c + ½)·cell.
//
// Resampling: the range image is a lattice of points; each 2×2 block of valid pixels is two
// triangles, and every cell centre a triangle covers takes the elevation interpolated linearly
// over it (the bilinear resampling of §2.1.3, exact on planes). Where triangles overlap (a
// surface seen above another) the highest wins. A block whose ranges differ by more than
// max_range_jump is an occlusion edge, not a surface: it is left out, so the ground hidden behind
// an obstacle stays unknown rather than bridged. A speckle — a pixel whose range agrees with none
// of its eight neighbours' within that jump (a single wrong disparity) — is no point: it neither
// enters the lattice nor stretches the grid's bounds. Cells no triangle covers are unknown (NaN);
// the hazard maps judge which unknown ground could hide a hazard (hazard_maps.hpp).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"

namespace palace::slad {

// Where the points are and how the rig was held when they were measured.
struct ViewGeometry {
  EulerAngles attitude;           // helicopter roll, pitch, yaw (eq. 2.11)
  double camera_pitch_rad = 0.0;  // θc, negative pointing down (eq. 2.9)
  // R_level_from_rig = E(φ, θ, ψ) · R_body_from_camera(θc).
  Eigen::Matrix3d RLevelFromRig() const;
};

// Refuses NaN or infinite angles and |roll|, |pitch| ≥ 90°, θc outside [−90°, 90°], naming the
// angle.
Status ValidateViewGeometry(const ViewGeometry& view);

struct ElevationOptions {
  int grid_cells = 400;           // N: the map is N×N (16..2048)
  double max_range_jump = 0.05;   // relative range difference that splits a 2×2 block
  double max_side_m = 200.0;      // the grid never spans more than this (far points clipped)
  double max_range_factor = 3.0;  // points beyond this × the median range are left out
  // Angular size of a pixel (1 / focal length, rad); > 0 lets the lattice be thinned to every
  // second pixel where pixels are less than half a cell on the ground. 0: every pixel.
  double pixel_angle_rad = 0.0;
};
Status ValidateElevationOptions(const ElevationOptions& options);

struct ElevationMap {
  cv::Mat elevation_m;   // CV_32FC1 N×N, up positive, relative to the camera; NaN unknown
  cv::Mat range_m;       // CV_32FC1 N×N, the camera range of each cell's surface (noise model)
  cv::Mat vertical_cos;  // CV_32FC1 N×N, |down component| of the unit ray to the cell
  double north_max_m = 0, east_min_m = 0, cell_m = 0;
  int lattice_stride = 1;           // the pixel step the map was built with
  cv::Mat uv_scratch;               // working image, reused
  std::vector<float> range_sample;  // working sample of ranges, reused
  int cells() const { return elevation_m.rows; }
  Eigen::Vector2d CellCenter(int row, int col) const;  // (north, east), level frame
  bool CellAt(const Eigen::Vector2d& ne_m, int* row, int* col) const;
  int known_cells() const;
};

// points_level: CV_32FC3 image of points in the level frame (NaN = no data), lattice order.
// ranges: CV_32FC1 of the same size, metres along each ray (for the range-jump test and the
// noise model). Fails when fewer than 3 points are finite or the points span no area. out's
// images are reused across calls of one grid size.
Status BuildElevationMap(const cv::Mat& points_level, const cv::Mat& ranges,
                         const ElevationOptions& options, ElevationMap* out);

// The unit ray of every pixel of `model` (CV_32FC3, rig frame, NaN where the model has none):
// computed once per model, reused for every range image through it.
Status UnitRays(const camera::CahvorModel& model, cv::Mat* rays_rig);

// Points in the level frame, relative to the camera centre, from a range image (metres along
// each pixel's ray, NaN = no data: what palace_stereo and palace_render write as range.pfm) and
// the rays of its model. Fails when the image is not CV_32FC1 of the rays' size.
Status PointsFromRangeImage(const cv::Mat& range_m, const cv::Mat& rays_rig,
                            const ViewGeometry& view, cv::Mat* points_level);

// The same from points in the rig frame (CV_32FC3, NaN = none; e.g. a range.ply read back into
// a lattice), relative to camera_center_rig: rotates them and writes their ranges.
Status PointsFromRigPoints(const cv::Mat& points_rig, const Eigen::Vector3d& camera_center_rig,
                           const ViewGeometry& view, cv::Mat* points_level, cv::Mat* ranges);

}  // namespace palace::slad
