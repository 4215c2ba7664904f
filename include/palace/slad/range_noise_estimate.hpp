// The disparity noise of a range map, estimated from the map alone: for a range map that comes
// without the stereo's own estimate (palace_stereo's stats.json), so that SLAD's roughness limit
// follows the rig that made it rather than palace's calibration (docs/slad.md, "Noise from the
// data").
//
// Disparity d = f·b / depth, and a plane in the scene is a plane in (u, v, d) for a pinhole
// camera, so over small blocks of the image the disparities of flat ground are affine in the
// pixel: the residuals of a plane fitted to each block measure the disparity noise. The fit is
// robust (refitted without residuals beyond 3 robust σ, so an outlier or a speckle does not count
// as noise), and the answer is the lower quartile of the blocks' σ: blocks over obstacles, edges
// and rough ground only lift the upper quantiles, so rough ground cannot raise the limit it is
// judged by. The σ is per pixel around the block's plane; errors correlated over the stereo's
// matching window are partly absorbed by the plane, which makes the estimate a lower bound of the
// per-pixel error (measured against palace's stereo: docs/slad.md).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>

#include "palace/core/expected.hpp"

namespace palace::slad {

struct RangeNoiseEstimate {
  double disparity_sigma_px = std::numeric_limits<double>::quiet_NaN();
  int blocks = 0;  // blocks fitted (enough valid pixels, not degenerate)
};

struct RangeNoiseEstimateOptions {
  int block_px = 9;                 // side of the fitted blocks
  double min_valid_fraction = 0.8;  // of a block's pixels, else the block is skipped
  int min_blocks = 20;              // fewer fitted blocks: no estimate (NaN)
};

// range_m: CV_32FC1, metres along each pixel's ray (NaN = none); rays_rig: the model's unit rays
// (UnitRays, CV_32FC3 of the same size); axis_rig: the camera's optical axis (CAHVOR's A);
// focal_baseline_px_m: f·b. Errors name the input; too little data gives a NaN estimate.
Expected<RangeNoiseEstimate> EstimateDisparityNoise(const cv::Mat& range_m, const cv::Mat& rays_rig,
                                                    const Eigen::Vector3d& axis_rig,
                                                    double focal_baseline_px_m,
                                                    const RangeNoiseEstimateOptions& options = {});

}  // namespace palace::slad
