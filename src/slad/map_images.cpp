#include "palace/slad/map_images.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

namespace palace::slad {
namespace {

// values (CV_32FC1) → colour over [lo, hi]; NaN black.
cv::Mat Colour(const cv::Mat& values, double lo, double hi, int colormap) {
  cv::Mat scaled(values.size(), CV_8UC1);
  const double span = std::max(1e-9, hi - lo);
  for (int r = 0; r < values.rows; ++r) {
    const float* v = values.ptr<float>(r);
    std::uint8_t* s = scaled.ptr<std::uint8_t>(r);
    for (int c = 0; c < values.cols; ++c) {
      const double t = std::isfinite(v[c]) ? std::clamp((double{v[c]} - lo) / span, 0.0, 1.0) : 0.0;
      s[c] = static_cast<std::uint8_t>(std::lround(255 * t));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, colormap);
  for (int r = 0; r < values.rows; ++r) {
    const float* v = values.ptr<float>(r);
    cv::Vec3b* out = colour.ptr<cv::Vec3b>(r);
    for (int c = 0; c < values.cols; ++c)
      if (!std::isfinite(v[c])) out[c] = cv::Vec3b(0, 0, 0);
  }
  return colour;
}

void Percentiles(const cv::Mat& values, double* lo, double* hi) {
  std::vector<float> v;
  for (int r = 0; r < values.rows; r += 2) {
    const float* p = values.ptr<float>(r);
    for (int c = 0; c < values.cols; c += 2)
      if (std::isfinite(p[c])) v.push_back(p[c]);
  }
  if (v.empty()) {
    *lo = 0;
    *hi = 1;
    return;
  }
  std::sort(v.begin(), v.end());
  *lo = v[v.size() / 50];
  *hi = v[v.size() - 1 - v.size() / 50];
}

cv::Mat Upscale(const cv::Mat& image, int scale) {
  if (scale <= 1) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return out;
}

void MarkSite(cv::Mat* image, const SladSite& site, double radius_cells, int scale) {
  if (!site.found) return;
  const cv::Point centre((site.col * scale) + scale / 2, (site.row * scale) + scale / 2);
  const int radius = std::max(2, static_cast<int>(std::lround(radius_cells * scale)));
  const int thickness = std::max(1, image->cols / 300);
  cv::circle(*image, centre, radius, cv::Scalar(255, 255, 255), thickness + 1, cv::LINE_AA);
  cv::circle(*image, centre, radius, cv::Scalar(0, 0, 0), thickness, cv::LINE_AA);
  const int arm = std::max(3, radius / 3);
  cv::line(*image, centre - cv::Point(arm, arm), centre + cv::Point(arm, arm),
           cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
  cv::line(*image, centre - cv::Point(arm, -arm), centre + cv::Point(arm, -arm),
           cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
}

cv::Mat Captioned(const cv::Mat& image, const std::string& caption) {
  cv::Mat out(image.rows + 28, image.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  image.copyTo(out(cv::Rect(0, 28, image.cols, image.rows)));
  cv::putText(out, caption, cv::Point(6, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0),
              1, cv::LINE_AA);
  return out;
}

// Safe landing: green where a lander fits (cost < 1), red hazard, dark red too close, black
// unknown; N×N, one pixel a cell.
cv::Mat SafeLandingCells(const ElevationMap& elevation, const HazardMaps& maps) {
  const int N = elevation.cells();
  cv::Mat out(N, N, CV_8UC3);
  for (int r = 0; r < N; ++r) {
    const float* z = maps.filled_m.ptr<float>(r);
    const std::uint8_t* hz = maps.hazard.ptr<std::uint8_t>(r);
    const float* cost = maps.cost.ptr<float>(r);
    cv::Vec3b* row = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < N; ++c) {
      if (!std::isfinite(z[c]))
        row[c] = cv::Vec3b(0, 0, 0);
      else if (hz[c])
        row[c] = cv::Vec3b(40, 40, 220);
      else if (cost[c] >= 1.0f)
        row[c] = cv::Vec3b(40, 40, 110);
      else
        row[c] = cv::Vec3b(60, 190, 60);
    }
  }
  return out;
}

}  // namespace

cv::Mat RenderSafeLandingMap(const ElevationMap& elevation, const HazardMaps& maps,
                             const SladSite& site, double lander_base_m, int scale) {
  cv::Mat image = Upscale(SafeLandingCells(elevation, maps), scale);
  MarkSite(&image, site, 0.5 * lander_base_m / elevation.cell_m, std::max(1, scale));
  return image;
}

SladMapImages RenderMapImages(const ElevationMap& elevation, const HazardMaps& maps,
                              const SladSite& site, double lander_base_m, int scale) {
  SladMapImages m;
  double lo = 0, hi = 1;
  Percentiles(elevation.elevation_m, &lo, &hi);
  m.elevation = Colour(elevation.elevation_m, lo, hi, cv::COLORMAP_TURBO);
  cv::Mat slope_deg = maps.slope_rad * (180.0 / 3.14159265358979323846);
  m.slope = Colour(slope_deg, 0, 30, cv::COLORMAP_INFERNO);
  m.roughness = Colour(maps.roughness_m, 0, 0.3, cv::COLORMAP_INFERNO);
  m.safe_distance = Colour(maps.distance_m, 0, lander_base_m, cv::COLORMAP_VIRIDIS);
  m.cost = Colour(maps.smoothed_cost, 0, 1, cv::COLORMAP_JET);
  const double radius_cells = 0.5 * lander_base_m / elevation.cell_m;
  for (cv::Mat* image : {&m.elevation, &m.slope, &m.roughness, &m.safe_distance, &m.cost}) {
    *image = Upscale(*image, scale);
    MarkSite(image, site, radius_cells, std::max(1, scale));
  }
  m.safe_landing = RenderSafeLandingMap(elevation, maps, site, lander_base_m, scale);
  const cv::Mat top[3] = {Captioned(m.elevation, "(a) elevation"),
                          Captioned(m.slope, "(b) slope, 0-30 deg"),
                          Captioned(m.roughness, "(c) roughness, 0-0.3 m")};
  const cv::Mat bottom[3] = {Captioned(m.safe_distance, "(d) safe distance"),
                             Captioned(m.cost, "(e) cost"),
                             Captioned(m.safe_landing, "(f) safe landing")};
  cv::Mat row1, row2;
  cv::hconcat(top, 3, row1);
  cv::hconcat(bottom, 3, row2);
  cv::vconcat(row1, row2, m.mosaic);
  return m;
}

cv::Mat MarkSiteOnImage(const cv::Mat& image, const SladSite& site) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else
    out = image.clone();
  const int size = std::max(8, out.cols / 30), thickness = std::max(2, out.cols / 200);
  if (site.found) {
    const cv::Point q(static_cast<int>(std::lround(site.pixel.x())),
                      static_cast<int>(std::lround(site.pixel.y())));
    for (const auto& [colour, t] : {std::pair{cv::Scalar(0, 0, 0), thickness + 2},
                                    std::pair{cv::Scalar(0, 255, 255), thickness}}) {
      cv::line(out, q - cv::Point(size, size), q + cv::Point(size, size), colour, t, cv::LINE_AA);
      cv::line(out, q - cv::Point(size, -size), q + cv::Point(size, -size), colour, t, cv::LINE_AA);
    }
  } else {
    cv::putText(out, "no safe site", cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, 0.9,
                cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  }
  return out;
}

}  // namespace palace::slad
