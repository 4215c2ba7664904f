#include "palace/sim/cahvor_renderer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "palace/sim/object_ids.hpp"

namespace palace::sim {
namespace {

// The CAHV part of a model with its image origin moved to (x0, y0) and its pixels divided s×s:
// x' = s (x − x0) + (s − 1)/2, likewise y'. Pixel centres stay consistent: the 1× pixel (i, j)
// covers exactly the s× pixels s i … s i + s − 1 (and rows alike), whose centres average to it.
camera::CahvModel ShiftedCahv(const camera::CahvModel& cahv, double x0, double y0, int s, int w,
                              int h) {
  const double k = s, c = 0.5 * (k - 1.0);
  return camera::CahvModel(cahv.C(), cahv.A(), k * (cahv.H() - x0 * cahv.A()) + c * cahv.A(),
                           k * (cahv.V() - y0 * cahv.A()) + c * cahv.A(), {s * w, s * h});
}

}  // namespace

Status ValidateSupersample(int supersample) {
  if (supersample < 1 || supersample > kMaxSupersample) {
    return MakeError(ErrorCode::kInvalidArgument, "supersample must be 1 to " +
                                                      std::to_string(kMaxSupersample) + ", got " +
                                                      std::to_string(supersample));
  }
  return Status::Ok();
}

Expected<std::unique_ptr<CahvorRenderer>> CahvorRenderer::Create(GlContext* context,
                                                                 const World& world,
                                                                 const camera::CahvorModel& model,
                                                                 int supersample) {
  PALACE_RETURN_IF_ERROR(ValidateSupersample(supersample));
  PALACE_RETURN_IF_ERROR(model.Validate());
  if (!model.size().known()) {
    return MakeError(ErrorCode::kInvalidArgument, "the camera model has no image size");
  }
  if (model.size().width_px > kMaxRenderSidePx || model.size().height_px > kMaxRenderSidePx ||
      static_cast<long long>(model.size().width_px) * model.size().height_px > kMaxRenderPixels)
    return MakeError(ErrorCode::kInvalidArgument,
                     "the camera model's image, " + std::to_string(model.size().width_px) + "x" +
                         std::to_string(model.size().height_px) +
                         ", is beyond what the renderer makes (" +
                         std::to_string(kMaxRenderSidePx) + " px a side, " +
                         std::to_string(kMaxRenderPixels) + " pixels)");
  std::unique_ptr<CahvorRenderer> r(new CahvorRenderer());
  r->m_model = model;
  r->m_supersample = supersample;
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
  auto scene = SceneRenderer::Create(context, world, supersample * r->m_linear_w,
                                     supersample * r->m_linear_h);
  if (!scene) return scene.error();
  r->m_scene = std::move(*scene);
  r->m_caster = std::make_unique<WorldRayCaster>(world);
  return r;
}

Expected<RenderedView> CahvorRenderer::Render(const camera::CahvorModel& posed) {
  RenderedView view;
  PALACE_RETURN_IF_ERROR(RenderInto(posed, &view));
  return view;
}

Status CahvorRenderer::RenderInto(const camera::CahvorModel& posed, RenderedView* out) {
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
  const int s = m_supersample;
  PALACE_RETURN_IF_ERROR(m_scene->RenderInto(
      ShiftedCahv(posed.cahv(), m_x0, m_y0, s, m_linear_w, m_linear_h), &m_linear));
  const Eigen::Matrix3d R_posed_from_model = b->second.R * m_R_frame_from_camera.transpose();

  const int w = m_model.size().width_px, h = m_model.size().height_px;
  // s×s box average (INTER_AREA at an integer factor): each 1× pixel integrates its area.
  if (s > 1) {
    cv::resize(m_linear.grey_u8, m_linear_grey, cv::Size(m_linear_w, m_linear_h), 0, 0,
               cv::INTER_AREA);
  }
  cv::remap(s > 1 ? m_linear_grey : m_linear.grey_u8, out->grey_u8, m_map_x, m_map_y,
            cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  if (!m_compute_truth) {
    out->range_m.release();
    out->object_id.release();
    out->triangle_id.release();
    out->point_ned.release();
    m_inexact = 0;
    return Status::Ok();
  }
  out->range_m.create(h, w, CV_32FC1);
  out->object_id.create(h, w, CV_32SC1);
  out->triangle_id.create(h, w, CV_32SC1);
  out->point_ned.create(h, w, CV_32FC3);
  const Eigen::Vector3d C = posed.C();
  std::atomic<int> inexact{0};
  // The maps are in 1× linear pixels; the triangle ids are s×.
  const auto scale = static_cast<float>(s);
  const float offset = 0.5f * (scale - 1.0f);
  // Rows are independent; the two halves of the image run on two threads.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    int local_inexact = 0;
    for (int y = rows.start; y < rows.end; ++y) {
      const float* map_x = m_map_x.ptr<float>(y);
      const float* map_y = m_map_y.ptr<float>(y);
      float* range_row = out->range_m.ptr<float>(y);
      int* object_row = out->object_id.ptr<int>(y);
      int* triangle_row = out->triangle_id.ptr<int>(y);
      cv::Vec3f* point_row = out->point_ned.ptr<cv::Vec3f>(y);
      const Eigen::Vector3d* rays = m_rays.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const TruthSample t = Truth(scale * map_x[x] + offset, scale * map_y[x] + offset, C,
                                    R_posed_from_model * rays[x], &local_inexact);
        range_row[x] = t.range_m;
        object_row[x] = t.object_id;
        triangle_row[x] = t.triangle;
        point_row[x] = t.point;
      }
    }
    inexact += local_inexact;
  });
  m_inexact = inexact.load();
  return Status::Ok();
}

CahvorRenderer::TruthSample CahvorRenderer::Truth(float mx, float my, const Eigen::Vector3d& C,
                                                  const Eigen::Vector3d& direction,
                                                  int* inexact) const {
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  TruthSample t{std::numeric_limits<float>::infinity(), kNoObject, -1, {kNan, kNan, kNan}};
  if (!std::isfinite(mx)) return t;
  const cv::Mat& tri = m_linear.triangle_id;
  const int x0 = static_cast<int>(std::floor(mx)), y0 = static_cast<int>(std::floor(my));
  // The 2×2 neighbourhood first, then 4×4 (the map keeps two 1× pixels, ≥ 2 s× ones, of margin).
  std::optional<RayHit> hit;
  bool any_surface = false;
  for (int half = 0; half <= 1 && !hit; ++half) {
    int candidates[16];
    int n = 0;
    for (int yy = y0 - half; yy <= y0 + 1 + half; ++yy) {
      const int* row = tri.ptr<int>(yy);
      for (int xx = x0 - half; xx <= x0 + 1 + half; ++xx) {
        const int id = row[xx];
        if (id < 0) continue;
        any_surface = true;
        if (std::find(candidates, candidates + n, id) == candidates + n) candidates[n++] = id;
      }
    }
    hit = m_caster->CastAmong(C, direction, candidates, n);
  }
  double range = 0;
  if (hit) {
    range = hit->range_m;
    t.object_id = hit->object_id;
    t.triangle = hit->triangle;
  } else if (any_surface) {
    // A sliver thinner than a linear pixel: the nearest linear pixel's truth.
    const int xn = static_cast<int>(std::lround(mx)), yn = static_cast<int>(std::lround(my));
    range = static_cast<double>(m_linear.range_m.at<float>(yn, xn));
    t.object_id = m_linear.object_id.at<int>(yn, xn);
    t.triangle = tri.at<int>(yn, xn);
    ++*inexact;
  } else {
    return t;
  }
  t.range_m = static_cast<float>(range);
  const Eigen::Vector3d p = C + range * direction;
  t.point =
      cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  return t;
}

}  // namespace palace::sim
