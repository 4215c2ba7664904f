// Pictures of SLAD's maps for a person (thesis Fig. 2.7, and the "X" of Fig. 2.6; the Stereo
// Display Tool of §3.1.5): colour PNG-ready BGR images, north up, unknown cells black, the
// chosen site's footprint circled and its centre marked.
#pragma once

#include <opencv2/core.hpp>

#include "palace/slad/elevation_map.hpp"
#include "palace/slad/hazard_maps.hpp"
#include "palace/slad/slad.hpp"

namespace palace::slad {

struct SladMapImages {
  cv::Mat elevation, slope, roughness, safe_distance, cost, safe_landing;  // CV_8UC3, N×N
  cv::Mat mosaic;  // the six, 3 × 2 with captions, as Fig. 2.7
};

// scale: pixels per cell of the output (1 = one pixel per cell).
SladMapImages RenderMapImages(const ElevationMap& elevation, const HazardMaps& maps,
                              const SladSite& site, double lander_base_m, int scale = 1);

// The safe-landing map alone (the mosaic's (f); the mission's report shows it at each decision).
cv::Mat RenderSafeLandingMap(const ElevationMap& elevation, const HazardMaps& maps,
                             const SladSite& site, double lander_base_m, int scale = 1);

// The camera image (grey or colour) with a large "X" on the site's pixel, or a "no safe site"
// caption.
cv::Mat MarkSiteOnImage(const cv::Mat& image, const SladSite& site);

}  // namespace palace::slad
