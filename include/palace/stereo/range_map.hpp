// Range map (thesis §2.1.2, step five): a 3D point and a range for every valid disparity, through
// the rectified left model, and the range noise to expect from the rig.
//
// For the rectified pair (shared A, H, V; baseline b along H) a disparity d at left pixel q
// puts the point at distance z = f·b / d along A, on q's ray: P = C + z·u/(u·A) for the ray's
// unit direction u. Range is |P − C|, metres along the pixel's ray (what SLAD reads).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "palace/camera/cahv_model.hpp"
#include "palace/core/expected.hpp"

namespace palace::stereo {

struct RangeMap {
  cv::Mat point_m;  // CV_32FC3, the models' frame (the rig frame), NaN where invalid
  cv::Mat range_m;  // CV_32FC1, metres along each rectified-left pixel's ray, NaN where invalid
};

// disparity: CV_32FC1 in rectified-left pixels (NaN = hole), the size of left_rectified.
// Disparities ≤ 0 are holes (a point at infinity has no range). out's images are reused.
Status RangeFromDisparity(const cv::Mat& disparity, const camera::CahvModel& left_rectified,
                          double baseline_m, RangeMap* out);

// The per-pixel mean of range images of one camera at one pose (frames taken while hovering):
// a pixel is a hole unless every frame ranged it, so each value averages exactly
// ranges.size() frames (SLAD's noise model counts them). All images CV_32FC1 of one size; out
// is reused. Errors name the frame that does not fit.
Status AverageRanges(const std::vector<cv::Mat>& ranges, cv::Mat* out);

// Expected 1σ range noise at distance z for a disparity noise σ_d (pixels):
// σ_z = z² σ_d / (f b), the derivative of z = f b / d.
double RangeSigma_m(double z_m, double focal_px, double baseline_m, double disparity_sigma_px);

// Binary little-endian PLY of the valid points (x y z float, plus grey as red = green = blue
// when grey is given, CV_8UC1 of the same size); any 3D viewer opens it.
Status WritePly(const std::string& path, const cv::Mat& point_m, const cv::Mat& grey = cv::Mat());

// The vertices (x, y, z) of a PLY file, ASCII or binary little-endian, whatever other vertex
// properties it has (colour, normals) and whatever elements follow. Errors name the file and
// what is wrong (no vertex element, no x/y/z, unsupported format, truncated).
Expected<std::vector<Eigen::Vector3f>> ReadPlyPoints(const std::string& path);

}  // namespace palace::stereo
