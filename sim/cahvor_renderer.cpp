#include "palace/sim/cahvor_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "palace/sim/object_ids.hpp"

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
  auto pose = model.ToIntrinsics();
  if (!pose) return pose.error();
  r->m_R_frame_from_camera = pose->second.R;
  r->m_map_x.create(h, w, CV_32FC1);
  r->m_map_y.create(h, w, CV_32FC1);
  r->m_rays.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
                   Eigen::Vector3d::Zero());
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
        r->m_rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                  static_cast<std::size_t>(x)] = ray.direction;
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
  r->m_caster = std::make_unique<WorldRayCaster>(world);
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
  const Eigen::Matrix3d R_posed_from_model = b->second.R * m_R_frame_from_camera.transpose();

  const int w = m_model.size().width_px, h = m_model.size().height_px;
  RenderedView out;
  cv::remap(linear->grey_u8, out.grey_u8, m_map_x, m_map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  out.range_m.create(h, w, CV_32FC1);
  out.object_id.create(h, w, CV_32SC1);
  out.triangle_id.create(h, w, CV_32SC1);
  out.point_ned.create(h, w, CV_32FC3);
  const Eigen::Vector3d C = posed.C();
  const cv::Mat& tri = linear->triangle_id;
  m_inexact = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float range = std::numeric_limits<float>::infinity();
      int object = kNoObject, triangle = -1;
      constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
      cv::Vec3f point(kNan, kNan, kNan);
      const float mx = m_map_x.at<float>(y, x), my = m_map_y.at<float>(y, x);
      if (std::isfinite(mx)) {
        const Eigen::Vector3d direction =
            R_posed_from_model * m_rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                        static_cast<std::size_t>(x)];
        const int x0 = static_cast<int>(std::floor(mx)), y0 = static_cast<int>(std::floor(my));
        // The 2×2 neighbourhood first, then 4×4 (the map keeps two pixels of margin).
        std::optional<RayHit> hit;
        bool any_surface = false;
        for (int half = 0; half <= 1 && !hit; ++half) {
          int candidates[16];
          int n = 0;
          for (int yy = y0 - half; yy <= y0 + 1 + half; ++yy) {
            for (int xx = x0 - half; xx <= x0 + 1 + half; ++xx) {
              const int t = tri.at<int>(yy, xx);
              if (t < 0) continue;
              any_surface = true;
              if (std::find(candidates, candidates + n, t) == candidates + n) candidates[n++] = t;
            }
          }
          hit = m_caster->CastAmong(C, direction, candidates, n);
        }
        if (hit) {
          range = static_cast<float>(hit->range_m);
          object = hit->object_id;
          triangle = hit->triangle;
          const Eigen::Vector3d p = C + hit->range_m * direction;
          point = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
        } else if (any_surface) {
          const int xn = static_cast<int>(std::lround(mx)), yn = static_cast<int>(std::lround(my));
          range = linear->range_m.at<float>(yn, xn);
          object = linear->object_id.at<int>(yn, xn);
          triangle = tri.at<int>(yn, xn);
          const Eigen::Vector3d p = C + static_cast<double>(range) * direction;
          point = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
          ++m_inexact;
        }
      }
      out.range_m.at<float>(y, x) = range;
      out.object_id.at<int>(y, x) = object;
      out.triangle_id.at<int>(y, x) = triangle;
      out.point_ned.at<cv::Vec3f>(y, x) = point;
    }
  }
  return out;
}

}  // namespace palace::sim
