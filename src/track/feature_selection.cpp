#include "palace/track/feature_selection.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace palace::track {

cv::Mat MinEigenvalueMap(const cv::Mat& grey, const cv::Rect& region, int template_side,
                         cv::Mat* isotropy) {
  cv::Mat out(region.height, region.width, CV_32FC1, cv::Scalar(-1));
  if (isotropy != nullptr)
    *isotropy = cv::Mat(region.height, region.width, CV_32FC1, cv::Scalar(-1));
  const int h = template_side / 2;
  // Gradients over the region grown by the template's half; valid one pixel inside the image.
  const cv::Rect grown(region.x - h, region.y - h, region.width + 2 * h, region.height + 2 * h);
  const cv::Rect inner(1, 1, grey.cols - 2, grey.rows - 2);
  const cv::Rect g = grown & inner;
  if (g.width <= 0 || g.height <= 0) return out;
  // Integral images of Ix², IxIy, Iy² over g.
  const int gw = g.width, gh = g.height;
  cv::Mat sxx(gh + 1, gw + 1, CV_64FC1, cv::Scalar(0)), sxy = sxx.clone(), syy = sxx.clone();
  for (int r = 0; r < gh; ++r) {
    const int y = g.y + r;
    const uchar* up = grey.ptr<uchar>(y - 1);
    const uchar* mid = grey.ptr<uchar>(y);
    const uchar* down = grey.ptr<uchar>(y + 1);
    double rxx = 0, rxy = 0, ryy = 0;
    for (int c = 0; c < gw; ++c) {
      const int x = g.x + c;
      const double ix = 0.5 * (mid[x + 1] - mid[x - 1]), iy = 0.5 * (down[x] - up[x]);
      rxx += ix * ix;
      rxy += ix * iy;
      ryy += iy * iy;
      sxx.at<double>(r + 1, c + 1) = sxx.at<double>(r, c + 1) + rxx;
      sxy.at<double>(r + 1, c + 1) = sxy.at<double>(r, c + 1) + rxy;
      syy.at<double>(r + 1, c + 1) = syy.at<double>(r, c + 1) + ryy;
    }
  }
  const double n = static_cast<double>(template_side) * template_side;
  for (int r = 0; r < region.height; ++r) {
    for (int c = 0; c < region.width; ++c) {
      // The template round (x, y) in g's coordinates; it must lie wholly inside g.
      const int x = region.x + c - h - g.x, y = region.y + r - h - g.y;
      if (x < 0 || y < 0 || x + template_side > gw || y + template_side > gh) continue;
      const int x2 = x + template_side, y2 = y + template_side;
      auto box = [&](const cv::Mat& s) {
        return s.at<double>(y2, x2) - s.at<double>(y, x2) - s.at<double>(y2, x) +
               s.at<double>(y, x);
      };
      const double a = box(sxx) / n, b = box(sxy) / n, d = box(syy) / n;
      const double root = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
      const double lambda_min = std::max(0.5 * (a + d) - root, 0.0);
      const double lambda_max = 0.5 * (a + d) + root;
      out.at<float>(r, c) = static_cast<float>(lambda_min);
      if (isotropy != nullptr)
        isotropy->at<float>(r, c) =
            lambda_max > 0 ? static_cast<float>(lambda_min / lambda_max) : 0.0f;
    }
  }
  return out;
}

Expected<FeatureCandidate> SelectFeature(const cv::Mat& grey, const Eigen::Vector2d& requested_px,
                                         int template_side, double max_distance_px,
                                         double min_isotropy, double min_eigenvalue) {
  const int reach = static_cast<int>(std::floor(max_distance_px));
  const int cx = static_cast<int>(std::lround(requested_px.x()));
  const int cy = static_cast<int>(std::lround(requested_px.y()));
  const cv::Rect region = cv::Rect(cx - reach, cy - reach, 2 * reach + 1, 2 * reach + 1) &
                          cv::Rect(0, 0, grey.cols, grey.rows);
  // best[0]: of all; best[1]: of those at least min_isotropy.
  FeatureCandidate best[2];
  double best_distance[2] = {0, 0};
  best[0].min_eigenvalue = best[1].min_eigenvalue = -1;
  if (region.width > 0 && region.height > 0) {
    cv::Mat isotropy;
    const cv::Mat eig = MinEigenvalueMap(grey, region, template_side, &isotropy);
    for (int r = 0; r < region.height; ++r) {
      for (int c = 0; c < region.width; ++c) {
        const double v = eig.at<float>(r, c);
        if (v < 0) continue;
        const Eigen::Vector2i p(region.x + c, region.y + r);
        const double d = (p.cast<double>() - requested_px).norm();
        if (d > max_distance_px) continue;
        const double iso = isotropy.at<float>(r, c);
        for (int k = 0; k < 2; ++k) {
          if (k == 1 && !(min_isotropy > 0 && iso >= min_isotropy)) continue;
          if (v > best[k].min_eigenvalue || (v == best[k].min_eigenvalue && d < best_distance[k])) {
            best[k] = {p, v, iso};
            best_distance[k] = d;
          }
        }
      }
    }
  }
  if (best[0].min_eigenvalue < 0)
    return MakeError(ErrorCode::kNotFound,
                     "no " + std::to_string(template_side) + " px template fits inside the " +
                         std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                         " image within " + std::to_string(max_distance_px) + " px of the request");
  if (best[1].min_eigenvalue >= 0 && best[1].min_eigenvalue >= min_eigenvalue) return best[1];
  return best[0];
}

std::vector<FeatureCandidate> SelectRingFeatures(const cv::Mat& grey,
                                                 const Eigen::Vector2d& centre_px, double inner_px,
                                                 double outer_px, int template_side, int count,
                                                 double min_separation_px, double min_eigenvalue,
                                                 double min_isotropy) {
  std::vector<FeatureCandidate> all, chosen;
  const int reach = static_cast<int>(std::ceil(outer_px));
  const int cx = static_cast<int>(std::lround(centre_px.x()));
  const int cy = static_cast<int>(std::lround(centre_px.y()));
  const cv::Rect region = cv::Rect(cx - reach, cy - reach, 2 * reach + 1, 2 * reach + 1) &
                          cv::Rect(0, 0, grey.cols, grey.rows);
  if (region.width <= 0 || region.height <= 0 || count <= 0) return chosen;
  cv::Mat isotropy;
  const cv::Mat eig = MinEigenvalueMap(grey, region, template_side, &isotropy);
  for (int r = 0; r < region.height; ++r) {
    for (int c = 0; c < region.width; ++c) {
      const double v = eig.at<float>(r, c);
      if (v < min_eigenvalue) continue;
      const Eigen::Vector2i p(region.x + c, region.y + r);
      const double d = (p.cast<double>() - centre_px).norm();
      if (d < inner_px || d > outer_px) continue;
      all.push_back({p, v, isotropy.at<float>(r, c)});
    }
  }
  const auto isotropic = [&](const FeatureCandidate& f) {
    return min_isotropy > 0 && f.isotropy >= min_isotropy;
  };
  std::sort(all.begin(), all.end(), [&](const FeatureCandidate& a, const FeatureCandidate& b) {
    if (isotropic(a) != isotropic(b)) return isotropic(a);
    if (a.min_eigenvalue != b.min_eigenvalue) return a.min_eigenvalue > b.min_eigenvalue;
    if (a.pixel.y() != b.pixel.y()) return a.pixel.y() < b.pixel.y();
    return a.pixel.x() < b.pixel.x();
  });
  for (const FeatureCandidate& f : all) {
    if (static_cast<int>(chosen.size()) >= count) break;
    bool far = true;
    for (const FeatureCandidate& q : chosen)
      far = far && (f.pixel - q.pixel).cast<double>().norm() >= min_separation_px;
    if (far) chosen.push_back(f);
  }
  return chosen;
}

}  // namespace palace::track
