#include "palace/stereo/range_map.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>

namespace palace::stereo {

Status RangeFromDisparity(const cv::Mat& disparity, const camera::CahvModel& left_rectified,
                          double baseline_m, RangeMap* out) {
  if (disparity.empty() || disparity.type() != CV_32FC1)
    return MakeError(ErrorCode::kInvalidArgument, "range map: disparity must be a CV_32FC1 image");
  if (left_rectified.size().width_px != disparity.cols ||
      left_rectified.size().height_px != disparity.rows)
    return MakeError(ErrorCode::kInvalidArgument,
                     "range map: the disparity image is not the rectified model's size");
  if (!(baseline_m > 0)) return MakeError(ErrorCode::kInvalidArgument, "range map: baseline <= 0");
  const double f = left_rectified.Internals().hs_px;
  const Eigen::Vector3d& C = left_rectified.C();
  const Eigen::Vector3d& A = left_rectified.A();
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  out->point_m.create(disparity.size(), CV_32FC3);
  out->range_m.create(disparity.size(), CV_32FC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    cv::Vec3f* p = out->point_m.ptr<cv::Vec3f>(y);
    float* r = out->range_m.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      camera::Ray ray;
      if (!(d[x] > 0) || !left_rectified.Unproject(Eigen::Vector2d(x, y), &ray)) {
        p[x] = cv::Vec3f(kNan, kNan, kNan);
        r[x] = kNan;
        continue;
      }
      const double z = f * baseline_m / static_cast<double>(d[x]);
      const double range = z / ray.direction.dot(A);
      const Eigen::Vector3d P = C + range * ray.direction;
      p[x] = cv::Vec3f(static_cast<float>(P.x()), static_cast<float>(P.y()),
                       static_cast<float>(P.z()));
      r[x] = static_cast<float>(range);
    }
  }
  return Status::Ok();
}

double RangeSigma_m(double z_m, double focal_px, double baseline_m, double disparity_sigma_px) {
  return z_m * z_m * disparity_sigma_px / (focal_px * baseline_m);
}

Status WritePly(const std::string& path, const cv::Mat& point_m, const cv::Mat& grey) {
  if (point_m.type() != CV_32FC3)
    return MakeError(ErrorCode::kInvalidArgument, path + ": points must be CV_32FC3");
  const bool colour = !grey.empty();
  if (colour && (grey.type() != CV_8UC1 || grey.size() != point_m.size()))
    return MakeError(ErrorCode::kInvalidArgument,
                     path + ": grey must be CV_8UC1 of the points' size");
  std::size_t count = 0;
  for (int y = 0; y < point_m.rows; ++y)
    for (int x = 0; x < point_m.cols; ++x)
      if (std::isfinite(point_m.at<cv::Vec3f>(y, x)[0])) ++count;
  std::ofstream out(path, std::ios::binary);
  if (!out) return MakeError(ErrorCode::kIoError, path + ": cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment palace_stereo range map (metres)\n"
      << "element vertex " << count << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colour) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  for (int y = 0; y < point_m.rows; ++y) {
    for (int x = 0; x < point_m.cols; ++x) {
      const cv::Vec3f p = point_m.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[0])) continue;
      out.write(reinterpret_cast<const char*>(&p[0]), 3 * sizeof(float));
      if (colour) {
        const std::uint8_t g = grey.at<std::uint8_t>(y, x);
        const std::uint8_t rgb[3] = {g, g, g};
        out.write(reinterpret_cast<const char*>(rgb), 3);
      }
    }
  }
  if (!out) return MakeError(ErrorCode::kIoError, path + ": write failed");
  return Status::Ok();
}

}  // namespace palace::stereo
