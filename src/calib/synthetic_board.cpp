#include "palace/calib/synthetic_board.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <random>
#include <string>

namespace palace::calib {

namespace {

constexpr int kMaxSupersample = 16;
constexpr float kNoUv = std::numeric_limits<float>::quiet_NaN();

// Uniform in [0, 1) from 53 bits of std::mt19937's output. mt19937's sequence is fixed by the
// standard but the std:: distributions are not, so this keeps poses and noise the same with
// every standard library.
double Uniform01(std::mt19937& rng) {
  const std::uint64_t high = static_cast<std::uint64_t>(rng()) >> 5;  // 27 bits
  const std::uint64_t low = static_cast<std::uint64_t>(rng()) >> 6;   // 26 bits
  return static_cast<double>((high << 26) | low) * 0x1.0p-53;
}

double Uniform(std::mt19937& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

std::string Num(double value) {
  return std::to_string(value);
}

Status ValidateSpec(const BoardSpec& spec) {
  if (spec.cols < 1 || spec.rows < 1) {
    return MakeError(ErrorCode::kInvalidArgument, "board must have at least one feature, got " +
                                                      std::to_string(spec.cols) + "x" +
                                                      std::to_string(spec.rows));
  }
  if (!std::isfinite(spec.spacing_m) || spec.spacing_m <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "board spacing must be positive and finite, got " + Num(spec.spacing_m));
  }
  if (spec.type == BoardType::kDots &&
      !(spec.dot_diameter_ratio > 0.0 && spec.dot_diameter_ratio < 1.0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "dot diameter ratio must lie in (0, 1), got " + Num(spec.dot_diameter_ratio));
  }
  return Status::Ok();
}

Status ValidateOptions(const BoardRenderOptions& options) {
  if (options.supersample < 1 || options.supersample > kMaxSupersample) {
    return MakeError(ErrorCode::kInvalidArgument, "supersample must lie in 1.." +
                                                      std::to_string(kMaxSupersample) + ", got " +
                                                      std::to_string(options.supersample));
  }
  // An upper bound keeps the blur kernel small enough to allocate.
  if (!(options.blur_sigma_px >= 0.0 && options.blur_sigma_px <= 50.0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "blur sigma must lie in [0, 50] px, got " + Num(options.blur_sigma_px));
  }
  if (!(options.noise_sigma_dn >= 0.0 && std::isfinite(options.noise_sigma_dn))) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "noise sigma must be finite and >= 0, got " + Num(options.noise_sigma_dn));
  }
  if (!std::isfinite(options.board_dn) || !std::isfinite(options.dot_dn) ||
      !std::isfinite(options.background_dn) || !std::isfinite(options.background_texture_dn)) {
    return MakeError(ErrorCode::kInvalidArgument, "grey levels must be finite");
  }
  if (!(options.margin_spacings >= 0.0 && options.margin_spacings <= 1000.0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "margin must lie in [0, 1000] spacings, got " + Num(options.margin_spacings));
  }
  return Status::Ok();
}

// A smooth texture in [-1, 1] over ray directions (u, v tangents), with periods of 0.11 to 0.23
// (60 to 120 px at 520 px focal length): visible structure, but never dot-sized.
std::int8_t BackgroundTexture(double u, double v) {
  constexpr double kTwoPi = 2.0 * kPi;
  const double t = 0.6 * std::sin(kTwoPi * u / 0.23) * std::sin(kTwoPi * v / 0.19) +
                   0.4 * std::sin(kTwoPi * (u + 0.7 * v) / 0.11);
  return static_cast<std::int8_t>(std::lround(127.0 * std::clamp(t, -1.0, 1.0)));
}

// Index of i reflected into [0, n) without repeating the edge (OpenCV's BORDER_REFLECT_101).
int Reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * n - 2 - i;
  }
  return i;
}

// Separable Gaussian blur with reflected borders. Implemented here rather than with
// cv::GaussianBlur so that the images do not depend on OpenCV's version or SIMD path.
void GaussianBlurInPlace(cv::Mat& image, double sigma) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.5 * sigma)));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  double total = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    const double w = std::exp(-0.5 * k * k / (sigma * sigma));
    kernel[static_cast<std::size_t>(k + radius)] = static_cast<float>(w);
    total += w;
  }
  for (float& w : kernel)
    w = static_cast<float>(static_cast<double>(w) / total);

  const int width = image.cols;
  const int height = image.rows;
  const auto padded_index = [radius](int n) {
    std::vector<int> index(static_cast<std::size_t>(n + 2 * radius));
    for (int i = -radius; i < n + radius; ++i) {
      index[static_cast<std::size_t>(i + radius)] = Reflect101(i, n);
    }
    return index;
  };
  const std::vector<int> x_index = padded_index(width);
  const std::vector<int> y_index = padded_index(height);

  cv::Mat horizontal(height, width, CV_32F);
  for (int y = 0; y < height; ++y) {
    const float* src = image.ptr<float>(y);
    float* dst = horizontal.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      float sum = 0.0f;
      for (int k = 0; k <= 2 * radius; ++k) {
        sum += kernel[static_cast<std::size_t>(k)] * src[x_index[static_cast<std::size_t>(x + k)]];
      }
      dst[x] = sum;
    }
  }
  for (int y = 0; y < height; ++y) {
    float* dst = image.ptr<float>(y);
    std::fill(dst, dst + width, 0.0f);
    for (int k = 0; k <= 2 * radius; ++k) {
      const float w = kernel[static_cast<std::size_t>(k)];
      const float* src = horizontal.ptr<float>(y_index[static_cast<std::size_t>(y + k)]);
      for (int x = 0; x < width; ++x)
        dst[x] += w * src[x];
    }
  }
}

// Zero-mean Gaussian noise by the Box–Muller transform of mt19937's output, for the same
// reason as Uniform01.
void AddNoise(cv::Mat& image, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  constexpr double kTwoPi = 2.0 * kPi;
  float* data = image.ptr<float>(0);  // continuous: created by this file
  const std::size_t n = image.total();
  for (std::size_t i = 0; i < n; i += 2) {
    // u1 in (0, 1] keeps the logarithm finite.
    const double u1 = (static_cast<double>(rng()) + 1.0) * 0x1.0p-32;
    const double u2 = static_cast<double>(rng()) * 0x1.0p-32;
    const double r = sigma * std::sqrt(-2.0 * std::log(u1));
    data[i] += static_cast<float>(r * std::cos(kTwoPi * u2));
    if (i + 1 < n) data[i + 1] += static_cast<float>(r * std::sin(kTwoPi * u2));
  }
}

// A camera's axes in its model's frame: x̂ ⟂ A along H, ŷ = Â × x̂, Â (columns). For a
// square-pixel model these are its camera frame; any orthonormal basis with Â would do for the
// ray cache, and this one makes the pose generator's "image +x" the camera's.
Eigen::Matrix3d CameraBasis(const camera::CahvorModel& model) {
  const Eigen::Vector3d a = model.A().normalized();
  const Eigen::Vector3d x = (model.H() - model.H().dot(a) * a).normalized();
  Eigen::Matrix3d basis;
  basis.col(0) = x;
  basis.col(1) = a.cross(x);
  basis.col(2) = a;
  return basis;
}

}  // namespace

BoardExtent BoardExtentOf(const BoardSpec& spec, double margin_spacings) {
  const double s = spec.spacing_m;
  // A chessboard's squares reach one spacing beyond its outer inner corners.
  const double pattern_pad = spec.type == BoardType::kChessboard ? s : 0.0;
  const double pad = pattern_pad + margin_spacings * s;
  BoardExtent extent;
  extent.min = Eigen::Vector2d(-pad, -pad);
  extent.max = Eigen::Vector2d((spec.cols - 1) * s + pad, (spec.rows - 1) * s + pad);
  return extent;
}

Expected<BoardRenderer> BoardRenderer::Create(const camera::CahvorModel& model, int supersample) {
  if (Status valid = model.Validate(); !valid) {
    return valid.error().WithContext("board renderer: camera model");
  }
  if (!model.size().known()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "board renderer: the camera model's image size is unknown");
  }
  if (supersample < 1 || supersample > kMaxSupersample) {
    return MakeError(ErrorCode::kInvalidArgument, "board renderer: supersample must lie in 1.." +
                                                      std::to_string(kMaxSupersample) + ", got " +
                                                      std::to_string(supersample));
  }
  BoardRenderer renderer;
  renderer.m_model = model;
  renderer.m_supersample = supersample;
  renderer.m_width = model.size().width_px;
  renderer.m_height = model.size().height_px;
  renderer.m_basis = CameraBasis(model);

  const int s = supersample;
  const int width = renderer.m_width;
  const std::size_t samples = static_cast<std::size_t>(width) *
                              static_cast<std::size_t>(renderer.m_height) *
                              static_cast<std::size_t>(s * s);
  renderer.m_uv.assign(2 * samples, kNoUv);
  renderer.m_texture.assign(
      static_cast<std::size_t>(width) * static_cast<std::size_t>(renderer.m_height), 0);

  const Eigen::Matrix3d basis = renderer.m_basis;
  float* uv_all = renderer.m_uv.data();
  std::int8_t* texture = renderer.m_texture.data();
  const std::size_t per_pixel = static_cast<std::size_t>(s * s);
  // Rows are independent, so the result does not depend on how they are shared out.
  cv::parallel_for_(cv::Range(0, renderer.m_height), [&](const cv::Range& rows) {
    for (int py = rows.start; py < rows.end; ++py) {
      for (int px = 0; px < width; ++px) {
        const std::size_t pixel = static_cast<std::size_t>(py) * static_cast<std::size_t>(width) +
                                  static_cast<std::size_t>(px);
        float* uv = uv_all + 2 * per_pixel * pixel;
        double sum_u = 0.0, sum_v = 0.0;
        int valid = 0;
        for (int j = 0; j < s; ++j) {
          for (int i = 0; i < s; ++i, uv += 2) {
            const Eigen::Vector2d q(px + (i + 0.5) / s - 0.5, py + (j + 0.5) / s - 0.5);
            camera::Ray ray;
            if (!model.Unproject(q, &ray)) continue;
            const Eigen::Vector3d d = basis.transpose() * ray.direction;
            if (!(d.z() > 1e-9)) continue;
            const double u = d.x() / d.z();
            const double v = d.y() / d.z();
            uv[0] = static_cast<float>(u);
            uv[1] = static_cast<float>(v);
            sum_u += u;
            sum_v += v;
            ++valid;
          }
        }
        // The texture varies over tens of pixels, so one value per pixel loses nothing.
        if (valid > 0) texture[pixel] = BackgroundTexture(sum_u / valid, sum_v / valid);
      }
    }
  });
  return renderer;
}

namespace {

// Rounded to the nearest level and clamped to 0..255.
cv::Mat QuantizedTo8Bit(const cv::Mat& image) {
  cv::Mat image_u8(image.rows, image.cols, CV_8UC1);
  for (int y = 0; y < image.rows; ++y) {
    const float* src = image.ptr<float>(y);
    std::uint8_t* dst = image_u8.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double value = std::floor(static_cast<double>(src[x]) + 0.5);
      dst[x] = static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
    }
  }
  return image_u8;
}

}  // namespace

Expected<cv::Mat> BoardRenderer::Render(const RigidTransform& T_frame_from_board,
                                        const BoardSpec& spec,
                                        const BoardRenderOptions& options) const {
  PALACE_RETURN_IF_ERROR(ValidateSpec(spec));
  PALACE_RETURN_IF_ERROR(ValidateOptions(options));
  if (options.supersample != m_supersample) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "options.supersample (" + std::to_string(options.supersample) +
                         ") differs from the renderer's (" + std::to_string(m_supersample) + ")");
  }
  if (!T_frame_from_board.R.allFinite() || !T_frame_from_board.t.allFinite()) {
    return MakeError(ErrorCode::kInvalidArgument, "board pose is not finite");
  }

  // In the board frame a sample's ray is o + λ (M (u, v, 1)), and it meets the board at
  // λ = −o.z / d.z.
  const RigidTransform board_from_frame = T_frame_from_board.Inverse();
  const Eigen::Matrix3d M = board_from_frame.R * m_basis;
  const Eigen::Vector3d o = board_from_frame * m_model.C();

  // The pattern is evaluated in units of the spacing.
  const double inv_spacing = 1.0 / spec.spacing_m;
  const BoardExtent extent = BoardExtentOf(spec, options.margin_spacings);
  const double x_min = extent.min.x() * inv_spacing, x_max = extent.max.x() * inv_spacing;
  const double y_min = extent.min.y() * inv_spacing, y_max = extent.max.y() * inv_spacing;
  // Truncation towards zero is floor for positive values: this offset keeps every in-board
  // coordinate positive, and is far cheaper than std::floor per sample.
  const int offset = static_cast<int>(std::ceil(-std::min(x_min, y_min))) + 2;
  const double offset_d = offset;
  const bool dots = spec.type == BoardType::kDots;
  const double radius = 0.5 * spec.dot_diameter_ratio;
  const double radius2 = radius * radius;
  const int cols = spec.cols;
  const int rows = spec.rows;
  const double board_dn = options.board_dn;
  const double dot_dn = options.dot_dn;
  const double background_dn = options.background_dn;
  const double texture_scale = options.background_texture_dn / 127.0;

  const int s = m_supersample;
  const int per_pixel = s * s;
  const double inv_per_pixel = 1.0 / per_pixel;
  const int width = m_width;
  const float* uv_all = m_uv.data();
  const std::int8_t* texture_all = m_texture.data();

  cv::Mat image(m_height, m_width, CV_32F);
  cv::parallel_for_(cv::Range(0, m_height), [&](const cv::Range& range) {
    for (int py = range.start; py < range.end; ++py) {
      float* out = image.ptr<float>(py);
      const std::size_t row_first = static_cast<std::size_t>(py) * static_cast<std::size_t>(width) *
                                    static_cast<std::size_t>(per_pixel);
      const float* uv = uv_all + 2 * row_first;
      const std::int8_t* texture =
          texture_all + static_cast<std::size_t>(py) * static_cast<std::size_t>(width);
      for (int px = 0; px < width; ++px) {
        const double background = background_dn + texture_scale * static_cast<double>(texture[px]);
        double sum = 0.0;
        for (int k = 0; k < per_pixel; ++k, uv += 2) {
          const double u = static_cast<double>(uv[0]);
          const double v = static_cast<double>(uv[1]);
          const double dz = M(2, 0) * u + M(2, 1) * v + M(2, 2);
          const double lambda = -o.z() / dz;
          double value = background;
          // False for NaN (no ray) and for the board behind the camera.
          if (lambda > 0.0) {
            const double x = (o.x() + lambda * (M(0, 0) * u + M(0, 1) * v + M(0, 2))) * inv_spacing;
            const double y = (o.y() + lambda * (M(1, 0) * u + M(1, 1) * v + M(1, 2))) * inv_spacing;
            if (x >= x_min && x <= x_max && y >= y_min && y <= y_max) {
              value = board_dn;
              if (dots) {
                const int col =
                    std::clamp(static_cast<int>(x + 0.5 + offset_d) - offset, 0, cols - 1);
                const int row =
                    std::clamp(static_cast<int>(y + 0.5 + offset_d) - offset, 0, rows - 1);
                const double ex = x - col;
                const double ey = y - row;
                if (ex * ex + ey * ey < radius2) value = dot_dn;
              } else {
                const int i = static_cast<int>(x + offset_d) - offset;
                const int j = static_cast<int>(y + offset_d) - offset;
                if (i >= -1 && i <= cols - 1 && j >= -1 && j <= rows - 1 && ((i + j) & 1) == 0) {
                  value = dot_dn;
                }
              }
            }
          }
          sum += value;
        }
        out[px] = static_cast<float>(sum * inv_per_pixel);
      }
    }
  });

  if (options.blur_sigma_px > 0.0) GaussianBlurInPlace(image, options.blur_sigma_px);
  if (options.noise_sigma_dn > 0.0) AddNoise(image, options.noise_sigma_dn, options.seed);

  return QuantizedTo8Bit(image);
}

cv::Mat RenderBoardImage(const camera::CahvorModel& model, const RigidTransform& T_frame_from_board,
                         const BoardSpec& spec, const BoardRenderOptions& options) {
  Expected<BoardRenderer> renderer = BoardRenderer::Create(model, options.supersample);
  if (!renderer) return {};
  Expected<cv::Mat> image = renderer->Render(T_frame_from_board, spec, options);
  if (!image) return {};
  return *image;
}

std::vector<Eigen::Vector2d> ProjectBoardFeatures(const camera::CahvorModel& model,
                                                  const RigidTransform& T_frame_from_board,
                                                  const BoardSpec& spec) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& point : BoardPoints(spec)) {
    Eigen::Vector2d q;
    if (!model.Project(T_frame_from_board * point, &q)) q.setConstant(NAN);
    pixels.push_back(q);
  }
  return pixels;
}

SyntheticRig DefaultSyntheticRig() {
  const camera::ImageSize size{640, 480};
  camera::CahvorIntrinsics left;
  left.fx_px = 520.0;
  left.fy_px = 519.0;
  left.cx_px = 322.5;
  left.cy_px = 236.5;
  left.r1 = -0.10;
  left.r2 = 0.02;
  camera::CahvorIntrinsics right;
  right.fx_px = 523.0;
  right.fy_px = 522.5;
  right.cx_px = 316.8;
  right.cy_px = 242.1;
  right.r1 = -0.098;
  right.r2 = 0.021;
  RigidTransform T_left_from_right;
  T_left_from_right.R = RotY(DegToRad(-0.6)) * RotX(DegToRad(0.3)) * RotZ(DegToRad(0.2));
  T_left_from_right.t = Eigen::Vector3d(0.30, 0.0, 0.0);
  SyntheticRig rig;
  rig.left = camera::CahvorModel::FromIntrinsics(left, RigidTransform{}, size);
  rig.right = camera::CahvorModel::FromIntrinsics(right, T_left_from_right, size);
  return rig;
}

namespace {

// Board points whose images must all lie inside: the features, then the outline of the board
// (with margin) at 16 points per edge, since distortion bows straight edges outwards.
std::vector<Eigen::Vector3d> FitPoints(const BoardSpec& spec, double margin_spacings) {
  std::vector<Eigen::Vector3d> points = BoardPoints(spec);
  const BoardExtent e = BoardExtentOf(spec, margin_spacings);
  constexpr int kPerEdge = 16;
  for (int k = 0; k < kPerEdge; ++k) {
    const double f = static_cast<double>(k) / kPerEdge;
    const double x = e.min.x() + f * (e.max.x() - e.min.x());
    const double y = e.min.y() + f * (e.max.y() - e.min.y());
    const double x_back = e.max.x() - f * (e.max.x() - e.min.x());
    const double y_back = e.max.y() - f * (e.max.y() - e.min.y());
    points.emplace_back(x, e.min.y(), 0.0);
    points.emplace_back(e.max.x(), y, 0.0);
    points.emplace_back(x_back, e.max.y(), 0.0);
    points.emplace_back(e.min.x(), y_back, 0.0);
  }
  return points;
}

bool FitsOneImage(const camera::CahvorModel& model, const BoardSpec& spec,
                  const RigidTransform& T_frame_from_board,
                  const std::vector<Eigen::Vector3d>& fit_points, const Eigen::Vector3d& centre,
                  double min_inside_px) {
  const camera::ImageSize size = model.size();
  if (!size.known()) return false;
  const double x_max = size.width_px - 1.0 - min_inside_px;
  const double y_max = size.height_px - 1.0 - min_inside_px;
  std::vector<Eigen::Vector2d> q(fit_points.size());
  for (std::size_t k = 0; k < fit_points.size(); ++k) {
    const Eigen::Vector3d p = T_frame_from_board * fit_points[k];
    if ((p - model.C()).dot(model.A()) <= 0.0) return false;
    if (!model.Project(p, &q[k])) return false;
    if (!(q[k].x() >= min_inside_px && q[k].x() <= x_max && q[k].y() >= min_inside_px &&
          q[k].y() <= y_max)) {
      return false;
    }
  }
  // Facing the camera: the board's +z (away from its printed face) along the line of sight.
  const Eigen::Vector3d line_of_sight = (T_frame_from_board * centre - model.C()).normalized();
  if (T_frame_from_board.R.col(2).dot(line_of_sight) < std::cos(DegToRad(60.0))) return false;
  // Rows along image +x, columns along image +y.
  const double max_turn = DegToRad(40.0);
  if (spec.cols > 1) {
    const Eigen::Vector2d row = q[static_cast<std::size_t>(spec.cols - 1)] - q[0];
    if (std::abs(std::atan2(row.y(), row.x())) > max_turn) return false;
  }
  if (spec.rows > 1) {
    const Eigen::Vector2d column = q[static_cast<std::size_t>((spec.rows - 1) * spec.cols)] - q[0];
    if (std::abs(std::atan2(-column.x(), column.y())) > max_turn) return false;
  }
  return true;
}

bool Fits(const SyntheticRig& rig, const BoardSpec& spec, const RigidTransform& T,
          const std::vector<Eigen::Vector3d>& fit_points, const Eigen::Vector3d& centre,
          double min_inside_px) {
  return FitsOneImage(rig.left, spec, T, fit_points, centre, min_inside_px) &&
         FitsOneImage(rig.right, spec, T, fit_points, centre, min_inside_px);
}

Eigen::Vector3d BoardCentre(const BoardSpec& spec) {
  return Eigen::Vector3d(0.5 * (spec.cols - 1) * spec.spacing_m,
                         0.5 * (spec.rows - 1) * spec.spacing_m, 0.0);
}

}  // namespace

bool BoardFitsBothImages(const SyntheticRig& rig, const BoardSpec& spec,
                         const RigidTransform& T_left_from_board, double margin_spacings,
                         double min_inside_px) {
  if (!ValidateSpec(spec)) return false;
  return Fits(rig, spec, T_left_from_board, FitPoints(spec, margin_spacings), BoardCentre(spec),
              min_inside_px);
}

namespace {

// Offsets are measured in the left camera's axes and image; the board starts midway between
// the cameras, on their mean axis, where it is centred in both images alike.
struct PlacementFrame {
  Eigen::Matrix3d left_axes;
  double fx, width_px, half_tan_x, half_tan_y;
  Eigen::Vector3d mid, axis;
};

PlacementFrame PlacementFrameOf(const SyntheticRig& rig) {
  PlacementFrame frame;
  frame.left_axes = CameraBasis(rig.left);
  const camera::CahvInternals internals = rig.left.cahv().Internals();
  frame.fx = internals.hs_px;
  const double fy = internals.vs_px;
  frame.width_px = rig.left.size().width_px;
  frame.half_tan_x = 0.5 * frame.width_px / frame.fx;
  frame.half_tan_y = 0.5 * rig.left.size().height_px / fy;
  frame.mid = 0.5 * (rig.left.C() + rig.right.C());
  frame.axis = (rig.left.A().normalized() + rig.right.A().normalized()).normalized();
  return frame;
}

}  // namespace

std::vector<RigidTransform> GenerateBoardPoses(const SyntheticRig& rig, const BoardSpec& spec,
                                               int count, std::uint32_t seed) {
  std::vector<RigidTransform> poses;
  if (count <= 0 || !ValidateSpec(spec) || !rig.left.Validate() || !rig.right.Validate() ||
      !rig.left.size().known() || !rig.right.size().known()) {
    return poses;
  }
  constexpr double kMargin = BoardRenderOptions{}.margin_spacings;
  constexpr double kInsidePx = 8.0;
  const std::vector<Eigen::Vector3d> fit_points = FitPoints(spec, kMargin);
  const Eigen::Vector3d centre_board = BoardCentre(spec);
  const BoardExtent extent = BoardExtentOf(spec, kMargin);
  const double board_width_m = extent.max.x() - extent.min.x();

  const PlacementFrame frame = PlacementFrameOf(rig);
  const Eigen::Matrix3d& left_axes = frame.left_axes;
  const double fx = frame.fx, width_px = frame.width_px;
  const double half_tan_x = frame.half_tan_x, half_tan_y = frame.half_tan_y;
  const Eigen::Vector3d &mid = frame.mid, &axis = frame.axis;

  // Target regions, (x, y) in {-1, 0, 1}: corners first (thesis §2.1.1 step 1: distortion is
  // observable only there), then the centre, then the edge midpoints.
  constexpr int kRegions[9][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, 0},
                                  {0, -1},  {0, 1},  {-1, 0}, {1, 0}};
  constexpr int kAttempts = 400;
  std::mt19937 rng(seed);

  for (int view = 0; view < count; ++view) {
    const int tx = kRegions[view % 9][0];
    const int ty = kRegions[view % 9][1];
    const bool corner = tx != 0 && ty != 0;
    const bool centre = tx == 0 && ty == 0;
    // Width fractions: smaller boards reach further into the corners, since the stereo
    // disparity shifts the board between the two images by more the nearer it is.
    const double f_lo = centre ? 0.30 : 0.25;
    const double f_hi = corner ? 0.40 : (centre ? 0.60 : 0.50);

    bool placed = false;
    for (int attempt = 0; attempt < kAttempts && !placed; ++attempt) {
      // Lower the size bound as attempts fail: a large tilted board may not fit both images
      // wherever it is put.
      const double shrink = std::min(1.0, attempt / 100.0);
      const double f = Uniform(rng, f_lo, f_hi - (f_hi - f_lo) * shrink);
      // Never face-on: oblique boards are what make the focal length observable.
      const double tilt = Uniform(rng, DegToRad(20.0), DegToRad(50.0));
      const double tilt_axis_angle = Uniform(rng, 0.0, 2.0 * kPi);
      const double spin = Uniform(rng, DegToRad(-20.0), DegToRad(20.0));
      double jitter_x = Uniform(rng, -0.3, 0.3);
      double jitter_y = Uniform(rng, -0.3, 0.3);
      const double reach = Uniform(rng, 0.92, 1.0);

      const Eigen::Vector3d tilt_axis(std::cos(tilt_axis_angle), std::sin(tilt_axis_angle), 0.0);
      const Eigen::Matrix3d R =
          left_axes * Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() * RotZ(spin);
      const double distance = fx * board_width_m / (f * width_px);
      const Eigen::Vector3d start = mid + distance * axis;
      // The pose with the board's centre moved by (ax, ay) half-image-widths in the left image.
      const auto pose_at = [&](double ax, double ay) {
        RigidTransform T;
        T.R = R;
        const Eigen::Vector3d c = start + distance * (ax * half_tan_x * left_axes.col(0) +
                                                      ay * half_tan_y * left_axes.col(1));
        T.t = c - R * centre_board;
        return T;
      };

      if (centre) {
        jitter_x *= 0.5;
        jitter_y *= 0.5;
        const RigidTransform T = pose_at(jitter_x, jitter_y);
        if (Fits(rig, spec, T, fit_points, centre_board, kInsidePx)) {
          poses.push_back(T);
          placed = true;
        }
        continue;
      }
      // Towards the target: the coordinate the region leaves free is jittered.
      const double dx = tx != 0 ? tx : jitter_x;
      const double dy = ty != 0 ? ty : jitter_y;
      if (!Fits(rig, spec, pose_at(0.0, 0.0), fit_points, centre_board, kInsidePx)) continue;
      // The farthest fitting step, by bisection: at 1.5 the board's centre is outside the
      // image, so the board cannot fit there.
      double lo = 0.0, hi = 1.5;
      for (int k = 0; k < 30; ++k) {
        const double m = 0.5 * (lo + hi);
        (Fits(rig, spec, pose_at(m * dx, m * dy), fit_points, centre_board, kInsidePx) ? lo : hi) =
            m;
      }
      const RigidTransform T = pose_at(reach * lo * dx, reach * lo * dy);
      if (Fits(rig, spec, T, fit_points, centre_board, kInsidePx)) {
        poses.push_back(T);
        placed = true;
      }
    }
    if (!placed) break;
  }
  return poses;
}

}  // namespace palace::calib

namespace palace::calib {

std::vector<RigidTransform> GenerateCornerPoses(const camera::CahvorModel& model,
                                                const BoardSpec& spec, std::uint32_t seed) {
  std::vector<RigidTransform> poses;
  if (!ValidateSpec(spec) || !model.Validate() || !model.size().known()) return poses;
  constexpr double kMargin = BoardRenderOptions{}.margin_spacings;
  const std::vector<Eigen::Vector3d> fit_points = FitPoints(spec, kMargin);
  const Eigen::Vector3d centre_board = BoardCentre(spec);
  const BoardExtent extent = BoardExtentOf(spec, kMargin);
  const double board_width_m = extent.max.x() - extent.min.x();
  const Eigen::Matrix3d axes = CameraBasis(model);
  const double fx = model.cahv().Internals().hs_px;
  const double w = model.size().width_px, h = model.size().height_px;
  std::mt19937 rng(seed);
  constexpr int kCorners[4][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
  constexpr int kAttempts = 400;
  for (const auto& corner : kCorners) {
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      // Start far out in the corner and move the target inwards as attempts fail.
      const double reach = Uniform(rng, 0.7, 0.85) - 0.4 * attempt / kAttempts;
      const double f = Uniform(rng, 0.3, 0.45);
      const double tilt = Uniform(rng, 0.0, DegToRad(30.0));
      const double tilt_axis_angle = Uniform(rng, 0.0, 2.0 * kPi);
      const Eigen::Vector3d tilt_axis(std::cos(tilt_axis_angle), std::sin(tilt_axis_angle), 0.0);
      RigidTransform T;
      T.R = axes * Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() *
            RotZ(Uniform(rng, DegToRad(-15.0), DegToRad(15.0)));
      camera::Ray ray;
      const Eigen::Vector2d target(0.5 * (w - 1) * (1 + corner[0] * reach),
                                   0.5 * (h - 1) * (1 + corner[1] * reach));
      if (!model.Unproject(target, &ray)) continue;
      const double depth_m = fx * board_width_m / (f * w);
      const Eigen::Vector3d c = ray.origin + depth_m / ray.direction.dot(model.A()) * ray.direction;
      T.t = c - T.R * centre_board;
      if (FitsOneImage(model, spec, T, fit_points, centre_board, 8.0)) {
        poses.push_back(T);
        break;
      }
    }
  }
  return poses;
}

}  // namespace palace::calib
