// Choosing the feature to track near a requested pixel (thesis §2.2, Fig. 2.9: "search a
// rectangular region for the best feature to track", with the freedom to move away from SLAD's
// pixel bounded so that an unsafe point is never tracked instead).
//
// Trackability is Shi and Tomasi's [9]: the smaller eigenvalue of the structure tensor
// G = mean over the template of ∇I ∇Iᵀ, gradients by central differences, in (grey levels/px)².
// Both eigenvalues large means the template is textured in two directions, so correlation has a
// sharp peak; a small one means an edge (slides along) or a flat patch (no peak).
//
// The smaller eigenvalue alone is not enough beside a high-contrast edge: a bright painted line
// on asphalt has the largest small eigenvalue around (the asphalt's grain along the line's
// edge), yet NCC is dominated by the line and slides along it — the campaign's feature slid
// metres along the lot's north–south stall lines a few metres up. The isotropy λ_min / λ_max
// (1: the same texture every way, 0: a clean edge) tells them apart; the selections can ask for
// a least isotropy.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "palace/core/expected.hpp"

namespace palace::track {

struct FeatureCandidate {
  Eigen::Vector2i pixel{0, 0};  // the template's centre, image px
  double min_eigenvalue = 0;    // (grey levels/px)²
  double isotropy = 0;          // λ_min / λ_max, [0, 1]
};

// The Shi–Tomasi value of the template_side window centred on every pixel of `region`
// (CV_32FC1, region.height × region.width; −1 where the template or its gradients would leave
// the image). grey: CV_8UC1. isotropy, if given: λ_min / λ_max there (CV_32FC1, 0 where flat,
// −1 where the map is).
cv::Mat MinEigenvalueMap(const cv::Mat& grey, const cv::Rect& region, int template_side,
                         cv::Mat* isotropy = nullptr);

// The most trackable template centre within max_distance_px of requested_px whose template lies
// inside the image (ties: the nearest). With min_isotropy > 0 the templates at least that
// isotropic come first: the best of them if its eigenvalue reaches min_eigenvalue, else the best
// of all. grey: CV_8UC1, requested_px inside the image. kNotFound when no template fits; the
// caller judges the eigenvalue.
Expected<FeatureCandidate> SelectFeature(const cv::Mat& grey, const Eigen::Vector2d& requested_px,
                                         int template_side, double max_distance_px,
                                         double min_isotropy = 0, double min_eigenvalue = 0);

// Up to `count` features with distance to centre_px in [inner_px, outer_px], eigenvalue at
// least min_eigenvalue, pairwise at least min_separation_px apart, best first (greedy); those
// at least min_isotropy before the others.
std::vector<FeatureCandidate> SelectRingFeatures(const cv::Mat& grey,
                                                 const Eigen::Vector2d& centre_px, double inner_px,
                                                 double outer_px, int template_side, int count,
                                                 double min_separation_px, double min_eigenvalue,
                                                 double min_isotropy = 0);

}  // namespace palace::track
