#include "palace/stereo/range_map.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "simd_targets.hpp"

namespace palace::stereo {

namespace {

// One row of the range map. A CAHV model's ray through (x, y) is along
// d = (H − xA) × (V − yA) = H×V + x·(V×A) + y·(A×H) (the A×A term vanishes), so d is linear in
// the pixel and d·A = (H×V)·A the same for every pixel: depth z along A gives the point
// C + (z / d·A)·d and the range (z / d·A)·|d| without normalising a ray per pixel.
PALACE_CLONES_AVX2 void RangeRow(const float* disparity, int W, const double* d0, const double* dx,
                                 const double* C, double fb_over_dA, float* point, float* range) {
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  for (int x = 0; x < W; ++x) {
    const double dxx = d0[0] + x * dx[0], dyy = d0[1] + x * dx[1], dzz = d0[2] + x * dx[2];
    const double t = fb_over_dA / static_cast<double>(disparity[x]);
    const bool valid = disparity[x] > 0;
    point[3 * x + 0] = valid ? static_cast<float>(C[0] + t * dxx) : kNan;
    point[3 * x + 1] = valid ? static_cast<float>(C[1] + t * dyy) : kNan;
    point[3 * x + 2] = valid ? static_cast<float>(C[2] + t * dzz) : kNan;
    range[x] = valid ? static_cast<float>(t * std::sqrt(dxx * dxx + dyy * dyy + dzz * dzz)) : kNan;
  }
}

}  // namespace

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
  const Eigen::Vector3d& A = left_rectified.A();
  const Eigen::Vector3d& H = left_rectified.H();
  const Eigen::Vector3d& V = left_rectified.V();
  // The sign that puts the rays in front of the camera (CahvRayDirection's), once.
  const double sign = H.cross(V).dot(A) < 0 ? -1.0 : 1.0;
  const Eigen::Vector3d d_origin = sign * H.cross(V), d_x = sign * V.cross(A),
                        d_y = sign * A.cross(H);
  const double dA = d_origin.dot(A);
  if (!(dA > 0) || !std::isfinite(dA))
    return MakeError(ErrorCode::kInvalidArgument, "range map: the rectified model has no rays");
  out->point_m.create(disparity.size(), CV_32FC3);
  out->range_m.create(disparity.size(), CV_32FC1);
  const Eigen::Vector3d& C = left_rectified.C();
  for (int y = 0; y < disparity.rows; ++y) {
    const Eigen::Vector3d d_row = d_origin + y * d_y;
    RangeRow(disparity.ptr<float>(y), disparity.cols, d_row.data(), d_x.data(), C.data(),
             f * baseline_m / dA, out->point_m.ptr<float>(y), out->range_m.ptr<float>(y));
  }
  return Status::Ok();
}

Status AverageRanges(const std::vector<cv::Mat>& ranges, cv::Mat* out) {
  if (ranges.empty())
    return MakeError(ErrorCode::kInvalidArgument, "range average: no range images");
  const cv::Size size = ranges[0].size();
  for (std::size_t k = 0; k < ranges.size(); ++k)
    if (ranges[k].empty() || ranges[k].type() != CV_32FC1 || ranges[k].size() != size)
      return MakeError(ErrorCode::kInvalidArgument,
                       "range average: frame " + std::to_string(k + 1) +
                           " is not a float range image of the first frame's size");
  out->create(size, CV_32FC1);
  const auto n = static_cast<float>(ranges.size());
  for (int y = 0; y < size.height; ++y) {
    float* o = out->ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      float sum = 0;
      for (const cv::Mat& r : ranges)
        sum += r.ptr<float>(y)[x];  // a NaN anywhere makes the sum NaN: a hole
      o[x] = sum / n;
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

Expected<std::vector<Eigen::Vector3f>> ReadPlyPoints(const std::string& path) {
  auto fail = [&](const std::string& m) {
    return MakeError(ErrorCode::kInvalidArgument, path + ": " + m);
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIoError, path + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return fail("not a PLY file");
  bool binary = false, in_vertex = false, seen_vertex = false;
  long long count = -1;
  struct Property {
    std::string name;
    int bytes;
    char kind;  // 'f' float, 'd' double, 'i' signed, 'u' unsigned
  };
  std::vector<Property> props;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      std::string f;
      words >> f;
      if (f == "binary_little_endian")
        binary = true;
      else if (f != "ascii")
        return fail("unsupported format '" + f + "' (ascii or binary_little_endian)");
    } else if (key == "element") {
      std::string name;
      long long n = 0;
      words >> name >> n;
      in_vertex = name == "vertex" && !seen_vertex;
      if (in_vertex) {
        if (seen_vertex || n < 0) return fail("bad vertex element");
        seen_vertex = true;
        count = n;
      } else if (!seen_vertex) {
        return fail("elements before 'vertex' are not supported");
      }
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      words >> type;
      if (type == "list") return fail("list properties in the vertex element are not supported");
      words >> name;
      const std::map<std::string, std::pair<int, char>> types = {
          {"float", {4, 'f'}},  {"float32", {4, 'f'}}, {"double", {8, 'd'}}, {"float64", {8, 'd'}},
          {"uchar", {1, 'u'}},  {"uint8", {1, 'u'}},   {"char", {1, 'i'}},   {"int8", {1, 'i'}},
          {"ushort", {2, 'u'}}, {"uint16", {2, 'u'}},  {"short", {2, 'i'}},  {"int16", {2, 'i'}},
          {"uint", {4, 'u'}},   {"uint32", {4, 'u'}},  {"int", {4, 'i'}},    {"int32", {4, 'i'}}};
      const auto t = types.find(type);
      if (t == types.end()) return fail("unknown property type '" + type + "'");
      props.push_back({name, t->second.first, t->second.second});
    } else if (key == "end_header") {
      break;
    }
  }
  if (!seen_vertex) return fail("no vertex element");
  int ix = -1, iy = -1, iz = -1;
  for (int i = 0; i < static_cast<int>(props.size()); ++i) {
    if (props[static_cast<std::size_t>(i)].name == "x") ix = i;
    if (props[static_cast<std::size_t>(i)].name == "y") iy = i;
    if (props[static_cast<std::size_t>(i)].name == "z") iz = i;
  }
  if (ix < 0 || iy < 0 || iz < 0) return fail("vertices need x, y and z properties");
  std::vector<Eigen::Vector3f> points;
  points.reserve(static_cast<std::size_t>(count));
  std::vector<double> values(props.size());
  for (long long v = 0; v < count; ++v) {
    for (std::size_t i = 0; i < props.size(); ++i) {
      const Property& p = props[i];
      if (!binary) {
        if (!(in >> values[i])) return fail("truncated at vertex " + std::to_string(v));
        continue;
      }
      unsigned char raw[8];
      if (!in.read(reinterpret_cast<char*>(raw), p.bytes))
        return fail("truncated at vertex " + std::to_string(v));
      if (p.kind == 'f') {
        float f;
        std::memcpy(&f, raw, 4);
        values[i] = f;
      } else if (p.kind == 'd') {
        std::memcpy(&values[i], raw, 8);
      } else {
        std::uint64_t u = 0;
        for (int b = p.bytes - 1; b >= 0; --b)
          u = (u << 8) | raw[b];
        if (p.kind == 'i' && (raw[p.bytes - 1] & 0x80)) u |= ~0ull << (8 * p.bytes);
        values[i] = p.kind == 'i' ? static_cast<double>(static_cast<std::int64_t>(u))
                                  : static_cast<double>(u);
      }
    }
    points.emplace_back(static_cast<float>(values[static_cast<std::size_t>(ix)]),
                        static_cast<float>(values[static_cast<std::size_t>(iy)]),
                        static_cast<float>(values[static_cast<std::size_t>(iz)]));
  }
  return points;
}

}  // namespace palace::stereo
