// Rasterising a World through a camera model with OpenGL: a grey image and, for every pixel,
// the exact range along its ray (the ground truth stereo is judged against).
//
// The camera's CAHV vectors become the GL transform directly: for d = P − C,
//   x_clip = (2/W) d·H + (1/W − 1) d·A,   y_clip = −(2/H) d·V + (1 − 1/H) d·A,   w = d·A,
// which puts the centre of pixel (x, y) — palace's pixel convention — exactly at the centre of
// GL's fragment (x, H − 1 − y). Range is computed per fragment from the interpolated world
// position (perspective-correct), in float: exact to ~1e-6 relative.
// CAHVOR distortion is not a linear map and is applied afterwards by resampling
// (CahvorRenderer, cahvor_renderer.hpp); this renderer takes the linear CAHV part.
#pragma once

#include <memory>
#include <opencv2/core.hpp>

#include "palace/camera/cahv_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/sim/gl_context.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

struct RenderedView {
  cv::Mat grey_u8;      // CV_8UC1, row 0 at the top
  cv::Mat range_m;      // CV_32FC1, metres from C along each pixel's ray; +inf where sky
  cv::Mat object_id;    // CV_32SC1, object_ids.hpp numbering; kNoObject where sky
  cv::Mat triangle_id;  // CV_32SC1, the scene triangle seen (WorldRayCaster's index); −1 sky
  cv::Mat point_ned;    // CV_32FC3, the surface point seen, world NED metres; NaN where sky.
                        // Filled by CahvorRenderer (exact ray hits); SceneRenderer leaves it empty.
};

class SceneRenderer {
 public:
  // Uploads the world's meshes into the (current) context. width/height: the image size.
  static Expected<std::unique_ptr<SceneRenderer>> Create(GlContext* context, const World& world,
                                                         int width_px, int height_px);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Renders the world through a CAHV camera whose vectors are in the world (NED) frame.
  // The model's size must equal the renderer's. near/far clip: 0.05 m and 2000 m.
  Expected<RenderedView> Render(const camera::CahvModel& camera);
  // The same into existing images: no allocation once they have the right size (per-frame use).
  Status RenderInto(const camera::CahvModel& camera, RenderedView* view);

  int triangle_count() const { return m_triangles; }

  // Exposure relative to the nominal one (> 0): scales the radiance before the 8-bit target
  // quantises and clips it, as a camera's shutter time does (auto-exposure, auto_exposure.hpp).
  void set_exposure_gain(double gain) { m_exposure_gain = gain; }
  double exposure_gain() const { return m_exposure_gain; }

  struct Gl;

 private:
  SceneRenderer() = default;
  static Status UploadGroundImage(const GlFunctions& gl, const GroundSpec& ground, Gl* g);
  GlContext* m_context = nullptr;
  std::unique_ptr<Gl> m_gl;
  int m_width = 0, m_height = 0, m_triangles = 0;
  LightingSpec m_lighting;
  double m_exposure_gain = 1.0;
};

}  // namespace palace::sim
