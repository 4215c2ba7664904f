#include "palace/slad/range_noise_estimate.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace palace::slad {
namespace {

Error EstimateError(const std::string& message) {
  return Error{ErrorCode::kInvalidArgument, "range noise estimate: " + message};
}

struct BlockSample {
  double u, v, d;
};

// The least-squares plane d = a + b·u + c·v over the samples whose `keep` is set; false when
// they lie on a line.
bool FitPlane(const std::vector<BlockSample>& s, const std::vector<char>& keep,
              Eigen::Vector3d* plane) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!keep[i]) continue;
    const Eigen::Vector3d a(1, s[i].u, s[i].v);
    ata += a * a.transpose();
    atb += a * s[i].d;
  }
  if (!(std::abs(ata.determinant()) > 1e-6)) return false;
  *plane = ata.ldlt().solve(atb);
  return true;
}

// 1.4826 · the median of |r|: σ of Gaussian residuals, robust to a few wild ones.
double RobustSigma(std::vector<double>* abs_residuals) {
  auto& r = *abs_residuals;
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  return 1.4826 * *mid;
}

// The block's residual σ after a robust refit (NaN when it cannot be fitted).
double BlockSigma(const std::vector<BlockSample>& s, std::vector<char>* keep,
                  std::vector<double>* abs_residuals) {
  keep->assign(s.size(), 1);
  Eigen::Vector3d plane;
  if (!FitPlane(s, *keep, &plane)) return std::numeric_limits<double>::quiet_NaN();
  auto residual = [&](const BlockSample& q) {
    return q.d - (plane[0] + plane[1] * q.u + plane[2] * q.v);
  };
  abs_residuals->clear();
  for (const BlockSample& q : s)
    abs_residuals->push_back(std::abs(residual(q)));
  const double first = RobustSigma(abs_residuals);
  for (std::size_t i = 0; i < s.size(); ++i)
    (*keep)[i] = std::abs(residual(s[i])) <= 3 * first + 1e-9 ? 1 : 0;
  if (!FitPlane(s, *keep, &plane)) return std::numeric_limits<double>::quiet_NaN();
  // The rms of the kept residuals, corrected for the plane's three fitted parameters.
  double sum2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if ((*keep)[i]) {
      sum2 += residual(s[i]) * residual(s[i]);
      ++n;
    }
  return n > 3 ? std::sqrt(sum2 / (n - 3)) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

Expected<RangeNoiseEstimate> EstimateDisparityNoise(const cv::Mat& range_m, const cv::Mat& rays_rig,
                                                    const Eigen::Vector3d& axis_rig,
                                                    double focal_baseline_px_m,
                                                    const RangeNoiseEstimateOptions& o) {
  if (range_m.empty() || range_m.type() != CV_32FC1)
    return EstimateError("the range map must be one float channel");
  if (rays_rig.size() != range_m.size() || rays_rig.type() != CV_32FC3)
    return EstimateError("the rays must be CV_32FC3 of the range map's size");
  if (!(focal_baseline_px_m > 0) || !std::isfinite(focal_baseline_px_m))
    return EstimateError("f·b must be a positive number of px·m");
  if (o.block_px < 4 || o.block_px > 64) return EstimateError("block side must be 4..64 px");
  if (!(o.min_valid_fraction > 0 && o.min_valid_fraction <= 1))
    return EstimateError("the valid fraction must be in (0, 1]");
  const Eigen::Vector3f axis = axis_rig.normalized().cast<float>();
  const int b = o.block_px;
  const auto min_valid = static_cast<std::size_t>(std::ceil(o.min_valid_fraction * b * b));
  std::vector<BlockSample> samples;
  std::vector<char> keep;
  std::vector<double> abs_residuals, sigmas;
  for (int y0 = 0; y0 + b <= range_m.rows; y0 += b)
    for (int x0 = 0; x0 + b <= range_m.cols; x0 += b) {
      samples.clear();
      for (int y = y0; y < y0 + b; ++y) {
        const float* r = range_m.ptr<float>(y);
        const cv::Vec3f* d = rays_rig.ptr<cv::Vec3f>(y);
        for (int x = x0; x < x0 + b; ++x) {
          const float depth = r[x] * (d[x][0] * axis.x() + d[x][1] * axis.y() + d[x][2] * axis.z());
          if (!(depth > 0) || !std::isfinite(depth)) continue;
          // Block-centred pixel coordinates keep the normal equations well conditioned.
          samples.push_back({x - x0 - 0.5 * (b - 1), y - y0 - 0.5 * (b - 1),
                             focal_baseline_px_m / double{depth}});
        }
      }
      if (samples.size() < min_valid) continue;
      const double sigma = BlockSigma(samples, &keep, &abs_residuals);
      if (std::isfinite(sigma)) sigmas.push_back(sigma);
    }
  RangeNoiseEstimate estimate;
  estimate.blocks = static_cast<int>(sigmas.size());
  if (estimate.blocks < o.min_blocks) return estimate;
  const auto quartile = sigmas.begin() + static_cast<std::ptrdiff_t>(sigmas.size() / 4);
  std::nth_element(sigmas.begin(), quartile, sigmas.end());
  estimate.disparity_sigma_px = *quartile;
  return estimate;
}

}  // namespace palace::slad
