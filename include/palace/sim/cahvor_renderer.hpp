// Rendering through a CAHVOR camera: the linear CAHV image, rendered large enough to cover
// every distorted pixel's ray, is resampled through the model's exact unprojection (the
// "post-warp" of thesis-style simulators, so that rectification downstream is exercised).
//
// For each output pixel q the ray is CahvorModel::Unproject(q) and its linear image position
// is the CAHV projection of that ray; the warp tables and the rays are computed once per
// model. Grey is interpolated bilinearly. Truth is exact, not interpolated: the pixel's ray is
// cast against the triangles that the four surrounding linear pixels saw (4×4 if none of
// those is hit), so range, object id and the side of every depth edge are those of the
// analytic CAHVOR ray, never a blend of foreground and background.
//
// Supersampling (geometric edges: paint, box and car outlines): with s > 1 the linear image is
// rasterised at s× its resolution, its grey box-averaged s×s back to 1× (pixel-area
// integration, as a real sensor does) and then post-warped as above; the truth is cast with
// candidates from the s× triangle ids, so it stays exact.
#pragma once

#include <memory>
#include <vector>

#include "palace/camera/cahvor_model.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/scene_renderer.hpp"

namespace palace::sim {

// The largest camera image the renderer makes. It keeps about 150 bytes a pixel (rays, warp
// tables, truth images) and a 6400×4800 model took 33 s and 4.5 GB a frame: 4096 px a side
// and 12.6 Mpx (4096×3072, about 2 GB) is far above any camera the project flies.
inline constexpr int kMaxRenderSidePx = 4096;
inline constexpr long long kMaxRenderPixels = 4096LL * 3072;

// Supersampling factors CahvorRenderer accepts: 1 (none), 2 or 3 samples per pixel and axis.
constexpr int kMaxSupersample = 3;
// kInvalidArgument unless supersample is 1 … kMaxSupersample.
Status ValidateSupersample(int supersample);

class CahvorRenderer {
 public:
  // model: vectors in the world (NED) frame, image size known. The linear image is at most
  // 3× the output size per axis; a lens whose distorted field needs more is refused.
  // supersample: 1 … kMaxSupersample grey samples per pixel and axis (see above).
  static Expected<std::unique_ptr<CahvorRenderer>> Create(GlContext* context, const World& world,
                                                          const camera::CahvorModel& model,
                                                          int supersample = 1);

  // Renders through the model. The camera may move between calls: pose is C, A, H, V, O of
  // `posed`, whose intrinsics (in its own camera frame) must equal the model's.
  Expected<RenderedView> Render(const camera::CahvorModel& posed);
  // The same into existing images: no allocation once they have the right size (per-frame use).
  Status RenderInto(const camera::CahvorModel& posed, RenderedView* view);

  const camera::CahvorModel& model() const { return m_model; }
  // Size of the intermediate linear image (GL renders supersample() times it per axis).
  cv::Size linear_size() const { return cv::Size(m_linear_w, m_linear_h); }
  int supersample() const { return m_supersample; }
  // The shutter's exposure relative to nominal (SceneRenderer::set_exposure_gain).
  void set_exposure_gain(double gain) { m_scene->set_exposure_gain(gain); }
  // false: grey only — the exact per-pixel truth (range, ids, points: most of a frame's time)
  // is not computed and those images are left empty. The flying simulator's cameras need none.
  void set_compute_truth(bool compute) { m_compute_truth = compute; }
  // Pixels of the last Render whose ray hit none of its candidate triangles and took the
  // nearest linear pixel's truth instead (slivers thinner than a linear pixel).
  int inexact_pixels() const { return m_inexact; }
  const WorldRayCaster& ray_caster() const { return *m_caster; }

 private:
  struct TruthSample {
    float range_m;
    int object_id, triangle;
    cv::Vec3f point;
  };
  CahvorRenderer() = default;
  // The exact truth of one output pixel whose s× linear-image position is (mx, my).
  TruthSample Truth(float mx, float my, const Eigen::Vector3d& C, const Eigen::Vector3d& direction,
                    int* inexact) const;
  camera::CahvorModel m_model;
  std::unique_ptr<SceneRenderer> m_scene;
  RenderedView m_linear;     // the last linear render (s× resolution), reused
  cv::Mat m_linear_grey;     // its grey box-averaged to 1× (s > 1 only), reused
  cv::Mat m_map_x, m_map_y;  // CV_32FC1: output pixel → linear-image pixel (NaN: no ray)
  std::vector<Eigen::Vector3d> m_rays;  // unit ray per output pixel, in m_model's frame
  Eigen::Matrix3d m_R_frame_from_camera = Eigen::Matrix3d::Identity();  // m_model's pose
  std::unique_ptr<WorldRayCaster> m_caster;
  int m_inexact = 0;
  double m_x0 = 0, m_y0 = 0;           // linear-image origin in the model's CAHV pixel coordinates
  int m_linear_w = 0, m_linear_h = 0;  // 1× linear image size
  int m_supersample = 1;
  bool m_compute_truth = true;
};

}  // namespace palace::sim
