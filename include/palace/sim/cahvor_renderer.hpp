// Rendering through a CAHVOR camera: the linear CAHV image, rendered large enough to cover
// every distorted pixel's ray, is resampled through the model's exact unprojection (the
// "post-warp" of thesis-style simulators, so that rectification downstream is exercised).
//
// For each output pixel q the ray is CahvorModel::Unproject(q) and its linear image position
// is the CAHV projection of that ray; the warp tables are computed once per model. Grey is
// interpolated bilinearly. Range is interpolated bilinearly where the four neighbours lie on
// one surface (within 1 %) and taken from the nearest neighbour across depth edges, so it is
// never a blend of foreground and background.
#pragma once

#include <memory>

#include "palace/camera/cahvor_model.hpp"
#include "palace/sim/scene_renderer.hpp"

namespace palace::sim {

class CahvorRenderer {
 public:
  // model: vectors in the world (NED) frame, image size known. The linear image is at most
  // 3× the output size per axis; a lens whose distorted field needs more is refused.
  static Expected<std::unique_ptr<CahvorRenderer>> Create(GlContext* context, const World& world,
                                                          const camera::CahvorModel& model);

  // Renders through the model. The camera may move between calls: pose is C, A, H, V, O of
  // `posed`, whose intrinsics (in its own camera frame) must equal the model's.
  Expected<RenderedView> Render(const camera::CahvorModel& posed);

  const camera::CahvorModel& model() const { return m_model; }
  // Size of the intermediate linear image.
  cv::Size linear_size() const { return cv::Size(m_linear_w, m_linear_h); }

 private:
  CahvorRenderer() = default;
  camera::CahvorModel m_model;
  std::unique_ptr<SceneRenderer> m_scene;
  cv::Mat m_map_x, m_map_y;   // CV_32FC1: output pixel → linear-image pixel (NaN: no ray)
  double m_x0 = 0, m_y0 = 0;  // linear-image origin in the model's CAHV pixel coordinates
  int m_linear_w = 0, m_linear_h = 0;
};

}  // namespace palace::sim
