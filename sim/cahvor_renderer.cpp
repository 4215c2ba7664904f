#include "palace/sim/cahvor_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace palace::sim {
namespace {

// The CAHV part of a model with its image origin moved to (x0, y0): x' = x − x0, y' = y − y0.
camera::CahvModel ShiftedCahv(const camera::CahvModel& cahv, double x0, double y0, int w, int h) {
  return camera::CahvModel(cahv.C(), cahv.A(), cahv.H() - x0 * cahv.A(), cahv.V() - y0 * cahv.A(),
                           {w, h});
}

}  // namespace

Expected<std::unique_ptr<CahvorRenderer>> CahvorRenderer::Create(GlContext* context,
                                                                 const World& world,
                                                                 const camera::CahvorModel& model) {
  PALACE_RETURN_IF_ERROR(model.Validate());
  if (!model.size().known()) {
    return MakeError(ErrorCode::kInvalidArgument, "the camera model has no image size");
  }
  std::unique_ptr<CahvorRenderer> r(new CahvorRenderer());
  r->m_model = model;
  const int w = model.size().width_px, h = model.size().height_px;
  r->m_map_x.create(h, w, CV_32FC1);
  r->m_map_y.create(h, w, CV_32FC1);
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      camera::Ray ray;
      Eigen::Vector2d q;
      float mx = std::numeric_limits<float>::quiet_NaN(), my = mx;
      if (model.Unproject(Eigen::Vector2d(x, y), &ray) &&
          model.cahv().Project(ray.origin + ray.direction, &q)) {
        mx = static_cast<float>(q.x());
        my = static_cast<float>(q.y());
        xmin = std::min(xmin, q.x());
        xmax = std::max(xmax, q.x());
        ymin = std::min(ymin, q.y());
        ymax = std::max(ymax, q.y());
      }
      r->m_map_x.at<float>(y, x) = mx;
      r->m_map_y.at<float>(y, x) = my;
    }
  }
  if (!std::isfinite(xmin)) {
    return MakeError(ErrorCode::kInvalidArgument, "no pixel of the camera model has a ray");
  }
  // Two pixels of margin for the bilinear neighbourhood.
  r->m_x0 = std::floor(xmin) - 2;
  r->m_y0 = std::floor(ymin) - 2;
  r->m_linear_w = static_cast<int>(std::ceil(xmax) - r->m_x0) + 3;
  r->m_linear_h = static_cast<int>(std::ceil(ymax) - r->m_y0) + 3;
  if (r->m_linear_w > 3 * w || r->m_linear_h > 3 * h) {
    return MakeError(ErrorCode::kUnsupported,
                     "the lens's distorted field needs a " + std::to_string(r->m_linear_w) + "x" +
                         std::to_string(r->m_linear_h) +
                         " linear image, more than 3x the output: too wide for a post-warp");
  }
  r->m_map_x -= r->m_x0;
  r->m_map_y -= r->m_y0;
  auto scene = SceneRenderer::Create(context, world, r->m_linear_w, r->m_linear_h);
  if (!scene) return scene.error();
  r->m_scene = std::move(*scene);
  return r;
}

Expected<RenderedView> CahvorRenderer::Render(const camera::CahvorModel& posed) {
  PALACE_RETURN_IF_ERROR(posed.Validate());
  // Same intrinsics, any pose: compare the camera-frame forms.
  auto a = m_model.ToIntrinsics();
  auto b = posed.ToIntrinsics();
  if (!a || !b) return MakeError(ErrorCode::kInvalidArgument, "the model has no intrinsic form");
  double ka[9], kb[9];
  a->first.ToArray(ka);
  b->first.ToArray(kb);
  for (int i = 0; i < 9; ++i) {
    if (std::abs(ka[i] - kb[i]) > 1e-9 * std::max(1.0, std::abs(ka[i]))) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "the posed camera's intrinsics differ from the renderer's model");
    }
  }
  auto linear = m_scene->Render(ShiftedCahv(posed.cahv(), m_x0, m_y0, m_linear_w, m_linear_h));
  if (!linear) return linear.error();

  const int w = m_model.size().width_px, h = m_model.size().height_px;
  RenderedView out;
  cv::remap(linear->grey_u8, out.grey_u8, m_map_x, m_map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  out.range_m.create(h, w, CV_32FC1);
  const cv::Mat& lr = linear->range_m;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float mx = m_map_x.at<float>(y, x), my = m_map_y.at<float>(y, x);
      float value = std::numeric_limits<float>::infinity();
      if (std::isfinite(mx)) {
        const int x0 = static_cast<int>(std::floor(mx)), y0 = static_cast<int>(std::floor(my));
        const float fx = mx - static_cast<float>(x0), fy = my - static_cast<float>(y0);
        const float r00 = lr.at<float>(y0, x0), r10 = lr.at<float>(y0, x0 + 1);
        const float r01 = lr.at<float>(y0 + 1, x0), r11 = lr.at<float>(y0 + 1, x0 + 1);
        const float lo = std::min({r00, r10, r01, r11}), hi = std::max({r00, r10, r01, r11});
        if (std::isfinite(hi) && hi - lo <= 0.01f * lo) {
          value = (r00 * (1 - fx) + r10 * fx) * (1 - fy) + (r01 * (1 - fx) + r11 * fx) * fy;
        } else {
          value =
              lr.at<float>(static_cast<int>(std::lround(my)), static_cast<int>(std::lround(mx)));
        }
      }
      out.range_m.at<float>(y, x) = value;
    }
  }
  return out;
}

}  // namespace palace::sim
