#include "palace/sim/scene_renderer.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "palace/io/image_file.hpp"
#include "palace/sim/object_ids.hpp"
#include "scene_mesh.hpp"

namespace palace::sim {
namespace {

constexpr double kNear_m = 0.05;
constexpr double kFar_m = 2000.0;
// Range written where nothing is drawn (sky); reported as +inf.
constexpr float kSkyRange = 1e30f;

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float albedo;
layout(location = 3) in float material;
layout(location = 4) in float object_id;
uniform mat4 world_to_clip;
out vec3 v_position;
out vec3 v_normal;
out float v_albedo;
flat out int v_material;
flat out int v_object;
void main() {
  v_position = position;
  v_normal = normal;
  v_albedo = albedo;
  v_material = int(material + 0.5);
  v_object = int(object_id + 0.5);
  gl_Position = world_to_clip * vec4(position, 1.0);
}
)";

// Asphalt: value noise over seven octaves, 2.5 cm to 1.6 m, hashed from integer cells (so the
// texture is the same wherever the camera is: stereo needs a world-fixed texture). An octave
// whose cells are smaller than a pixel's footprint would alias — differently in the two
// cameras, which stereo would see as noise — where a camera's pixels integrate it away, so it
// fades to its mean as the footprint grows from ½ to 1 cell: the analytic form of
// supersampling.
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_position;
in vec3 v_normal;
in float v_albedo;
flat in int v_material;
flat in int v_object;
uniform vec3 camera_centre;
uniform vec3 to_sun;
uniform float light_level;
uniform float texture_seed;
// A photograph of ground instead of the procedural texture (GroundSpec::texture_image): sampled
// with mirrored repeats and trilinear mipmaps (the mipmaps do what the fading octaves do for
// the procedural texture), its mean scaled to the procedural texture's.
uniform sampler2D ground_image;
uniform int use_image;
uniform vec2 image_scale;
uniform float image_gain;
layout(location = 0) out float grey;
layout(location = 1) out float range_m;
layout(location = 2) out int object_id;
layout(location = 3) out int triangle_id;

uint Hash(uvec2 c) {
  uint h = c.x * 0x8da6b343u ^ c.y * 0xd8163841u ^ floatBitsToUint(texture_seed) * 0xcb1ab31fu;
  h ^= h >> 15; h *= 0x2c1b3c6du; h ^= h >> 12; h *= 0x297a2d39u; h ^= h >> 15;
  return h;
}
float Cell(ivec2 c) { return float(Hash(uvec2(c)) & 0xffffu) / 65535.0; }
float ValueNoise(vec2 p) {
  vec2 i = floor(p);
  vec2 f = p - i;
  vec2 w = f * f * (3.0 - 2.0 * f);
  ivec2 c = ivec2(i);
  float a = Cell(c), b = Cell(c + ivec2(1, 0)), d = Cell(c + ivec2(0, 1)), e = Cell(c + ivec2(1, 1));
  return mix(mix(a, b, w.x), mix(d, e, w.x), w.y);
}
float Asphalt(vec2 ne, float footprint) {
  float t = 0.0, amplitude = 0.5, total = 0.0;
  float wavelength = 1.6;
  for (int k = 0; k < 7; ++k) {
    float keep = 1.0 - smoothstep(0.5, 1.0, footprint / wavelength);
    t += amplitude * mix(0.5, ValueNoise(ne / wavelength + vec2(17.0 * float(k))), keep);
    total += amplitude;
    amplitude *= 0.85;
    wavelength *= 0.5;
  }
  return 0.55 + 1.3 * (t / total - 0.5);
}
void main() {
  vec2 ne = v_position.xy + v_position.z;
  float footprint = max(length(dFdx(ne)), length(dFdy(ne)));
  float texture_value = 1.0;
  if (v_material == 0 || v_material == 3) texture_value = Asphalt(ne, footprint);
  if (v_material == 0 && use_image == 1)
    texture_value = image_gain * texture(ground_image, vec2(ne.y, ne.x) * image_scale).r;
  if (v_material == 2) texture_value = 0.95 + 0.1 * Asphalt(v_position.xy * 3.0, 3.0 * footprint);
  vec3 n = normalize(v_normal);
  float lambert = abs(dot(n, to_sun));
  float shade = 0.35 + 0.65 * lambert;
  grey = clamp(v_albedo * texture_value * shade * light_level * 2.2, 0.0, 1.0);
  range_m = length(v_position - camera_centre);
  object_id = v_object;
  triangle_id = gl_PrimitiveID;
}
)";

Expected<GLuint> Compile(const GlFunctions& gl, GLenum type, const char* source) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
    gl.DeleteShader(shader);
    return MakeError(ErrorCode::kUnsupported, std::string("shader does not compile: ") + log);
  }
  return shader;
}

}  // namespace

struct SceneRenderer::Gl {
  GLuint program = 0, vao = 0, vbo = 0, fbo = 0, grey_rb = 0, range_rb = 0, object_rb = 0,
         triangle_rb = 0, depth_rb = 0, ground_texture = 0;
  GLint world_to_clip = -1, camera_centre = -1, to_sun = -1, light_level = -1, seed = -1;
  GLint ground_image = -1, use_image = -1, image_scale = -1, image_gain = -1;
  float image_scale_u = 0, image_scale_v = 0, image_gain_value = 1;
  float texture_seed = 0;
  std::vector<unsigned char> grey;
  std::vector<float> range;
  std::vector<int> object, triangle;
};

namespace {

// The procedural texture's mean (Asphalt: 0.55 + 1.3·(t − 0.5), t's mean ½): a photograph is
// scaled to it, so the ground's albedo means the same with either.
constexpr double kProceduralMean = 0.55;

}  // namespace

// The ground photograph as a mipmapped single-channel texture, repeated mirrored.
Status SceneRenderer::UploadGroundImage(const GlFunctions& gl, const GroundSpec& ground, Gl* g) {
  auto image = io::ReadImage(ground.texture_image, io::ImageColour::kGrey);
  if (!image) return image.error().WithContext("ground.texture_image");
  const double mean = cv::mean(*image)[0] / 255.0;
  if (!(mean > 1.0 / 255))
    return MakeError(ErrorCode::kInvalidArgument,
                     "ground.texture_image: " + ground.texture_image + ": the image is black");
  cv::Mat rows_up;  // GL's first row is the image's bottom: v grows northwards (continuous)
  cv::flip(*image, rows_up, 0);
  gl.GenTextures(1, &g->ground_texture);
  gl.BindTexture(GL_TEXTURE_2D, g->ground_texture);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, rows_up.cols, rows_up.rows, 0, GL_RED, GL_UNSIGNED_BYTE,
                rows_up.data);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_MIRRORED_REPEAT);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_MIRRORED_REPEAT);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.GenerateMipmap(GL_TEXTURE_2D);
  g->image_scale_u = static_cast<float>(1.0 / (ground.texture_m_per_px * rows_up.cols));
  g->image_scale_v = static_cast<float>(1.0 / (ground.texture_m_per_px * rows_up.rows));
  g->image_gain_value = static_cast<float>(kProceduralMean / mean);
  if (gl.GetError() != GL_NO_ERROR)
    return MakeError(ErrorCode::kUnsupported, "OpenGL error while loading the ground image");
  return Status::Ok();
}

Expected<std::unique_ptr<SceneRenderer>> SceneRenderer::Create(GlContext* context,
                                                               const World& world, int width_px,
                                                               int height_px) {
  if (width_px < 1 || height_px < 1 || width_px > 8192 || height_px > 8192) {
    return MakeError(ErrorCode::kInvalidArgument, "image size outside 1..8192");
  }
  PALACE_RETURN_IF_ERROR(ValidateWorld(world));
  PALACE_RETURN_IF_ERROR(context->MakeCurrent());
  const GlFunctions& gl = context->gl();
  std::unique_ptr<SceneRenderer> r(new SceneRenderer());
  r->m_context = context;
  r->m_gl = std::make_unique<Gl>();
  r->m_width = width_px;
  r->m_height = height_px;
  r->m_lighting = world.lighting;
  Gl& g = *r->m_gl;
  g.texture_seed = static_cast<float>(world.ground.texture_seed);

  auto vs = Compile(gl, GL_VERTEX_SHADER, kVertexShader);
  if (!vs) return vs.error();
  auto fs = Compile(gl, GL_FRAGMENT_SHADER, kFragmentShader);
  if (!fs) return fs.error();
  g.program = gl.CreateProgram();
  gl.AttachShader(g.program, *vs);
  gl.AttachShader(g.program, *fs);
  gl.LinkProgram(g.program);
  gl.DeleteShader(*vs);
  gl.DeleteShader(*fs);
  GLint linked = 0;
  gl.GetProgramiv(g.program, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE)
    return MakeError(ErrorCode::kUnsupported, "the scene shader does not link");
  g.world_to_clip = gl.GetUniformLocation(g.program, "world_to_clip");
  g.camera_centre = gl.GetUniformLocation(g.program, "camera_centre");
  g.to_sun = gl.GetUniformLocation(g.program, "to_sun");
  g.light_level = gl.GetUniformLocation(g.program, "light_level");
  g.seed = gl.GetUniformLocation(g.program, "texture_seed");
  g.ground_image = gl.GetUniformLocation(g.program, "ground_image");
  g.use_image = gl.GetUniformLocation(g.program, "use_image");
  g.image_scale = gl.GetUniformLocation(g.program, "image_scale");
  g.image_gain = gl.GetUniformLocation(g.program, "image_gain");
  if (!world.ground.texture_image.empty())
    PALACE_RETURN_IF_ERROR(UploadGroundImage(gl, world.ground, &g));

  const std::vector<internal::Vertex> mesh = internal::BuildSceneMesh(world);
  r->m_triangles = static_cast<int>(mesh.size() / 3);
  gl.GenVertexArrays(1, &g.vao);
  gl.BindVertexArray(g.vao);
  gl.GenBuffers(1, &g.vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.size() * sizeof(internal::Vertex)),
                mesh.data(), GL_STATIC_DRAW);
  const auto stride = static_cast<GLsizei>(sizeof(internal::Vertex));
  const struct {
    GLuint index;
    GLint size;
    std::size_t offset;
  } attributes[] = {{0, 3, offsetof(internal::Vertex, position)},
                    {1, 3, offsetof(internal::Vertex, normal)},
                    {2, 1, offsetof(internal::Vertex, albedo)},
                    {3, 1, offsetof(internal::Vertex, material)},
                    {4, 1, offsetof(internal::Vertex, object_id)}};
  for (const auto& a : attributes) {
    gl.VertexAttribPointer(a.index, a.size, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(a.offset));
    gl.EnableVertexAttribArray(a.index);
  }

  gl.GenFramebuffers(1, &g.fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  const struct {
    GLuint* rb;
    GLenum format;
    GLenum attachment;
  } targets[] = {{&g.grey_rb, GL_R8, GL_COLOR_ATTACHMENT0},
                 {&g.range_rb, GL_R32F, GL_COLOR_ATTACHMENT1},
                 {&g.object_rb, GL_R32I, GL_COLOR_ATTACHMENT2},
                 {&g.triangle_rb, GL_R32I, GL_COLOR_ATTACHMENT3},
                 {&g.depth_rb, GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT}};
  for (const auto& t : targets) {
    gl.GenRenderbuffers(1, t.rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, *t.rb);
    gl.RenderbufferStorage(GL_RENDERBUFFER, t.format, width_px, height_px);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, t.attachment, GL_RENDERBUFFER, *t.rb);
  }
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return MakeError(ErrorCode::kUnsupported, "the grey + range + id framebuffer is incomplete");
  }
  g.grey.resize(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px));
  g.range.resize(g.grey.size());
  g.object.resize(g.grey.size());
  g.triangle.resize(g.grey.size());
  if (gl.GetError() != GL_NO_ERROR) {
    return MakeError(ErrorCode::kUnsupported, "OpenGL error while setting up the renderer");
  }
  return r;
}

SceneRenderer::~SceneRenderer() {
  if (!m_gl || m_context == nullptr || !m_context->MakeCurrent()) return;
  const GlFunctions& gl = m_context->gl();
  gl.DeleteFramebuffers(1, &m_gl->fbo);
  for (GLuint* rb :
       {&m_gl->grey_rb, &m_gl->range_rb, &m_gl->object_rb, &m_gl->triangle_rb, &m_gl->depth_rb})
    gl.DeleteRenderbuffers(1, rb);
  gl.DeleteBuffers(1, &m_gl->vbo);
  if (m_gl->ground_texture != 0) gl.DeleteTextures(1, &m_gl->ground_texture);
  gl.DeleteVertexArrays(1, &m_gl->vao);
  gl.DeleteProgram(m_gl->program);
}

Expected<RenderedView> SceneRenderer::Render(const camera::CahvModel& camera) {
  RenderedView view;
  PALACE_RETURN_IF_ERROR(RenderInto(camera, &view));
  return view;
}

Status SceneRenderer::RenderInto(const camera::CahvModel& camera, RenderedView* out) {
  PALACE_RETURN_IF_ERROR(camera.Validate());
  if (camera.size().width_px != m_width || camera.size().height_px != m_height) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the camera model is " + std::to_string(camera.size().width_px) + "x" +
                         std::to_string(camera.size().height_px) + ", the renderer " +
                         std::to_string(m_width) + "x" + std::to_string(m_height));
  }
  PALACE_RETURN_IF_ERROR(m_context->MakeCurrent());
  const GlFunctions& gl = m_context->gl();
  Gl& g = *m_gl;

  // The CAHV projection as a 4×4 matrix on world points (see the header).
  const double W = m_width, Hh = m_height;
  const Eigen::Vector3d& C = camera.C();
  const Eigen::Vector3d rx = (2.0 / W) * camera.H() + (1.0 / W - 1.0) * camera.A();
  const Eigen::Vector3d ry = -(2.0 / Hh) * camera.V() + (1.0 - 1.0 / Hh) * camera.A();
  const Eigen::Vector3d rw = camera.A();
  const double za = (kFar_m + kNear_m) / (kFar_m - kNear_m);
  const double zb = -2.0 * kFar_m * kNear_m / (kFar_m - kNear_m);
  Eigen::Matrix4d M;
  M.row(0) << rx.transpose(), -rx.dot(C);
  M.row(1) << ry.transpose(), -ry.dot(C);
  M.row(2) << za * rw.transpose(), -za * rw.dot(C) + zb;
  M.row(3) << rw.transpose(), -rw.dot(C);
  const Eigen::Matrix4f Mf = M.cast<float>();  // column-major, as GL expects

  const double az = m_lighting.sun_azimuth_rad, el = m_lighting.sun_elevation_rad;
  gl.BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                            GL_COLOR_ATTACHMENT3};
  gl.DrawBuffers(4, buffers);
  gl.Viewport(0, 0, m_width, m_height);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  const float black[] = {0.0f, 0.0f, 0.0f, 0.0f};
  const float sky[] = {kSkyRange, 0.0f, 0.0f, 0.0f};
  gl.ClearBufferfv(GL_COLOR, 0, black);
  gl.ClearBufferfv(GL_COLOR, 1, sky);
  const GLint none[] = {kNoObject, 0, 0, 0};
  gl.ClearBufferiv(GL_COLOR, 2, none);
  gl.ClearBufferiv(GL_COLOR, 3, none);
  gl.Clear(GL_DEPTH_BUFFER_BIT);
  gl.UseProgram(g.program);
  gl.UniformMatrix4fv(g.world_to_clip, 1, GL_FALSE, Mf.data());
  gl.Uniform3f(g.camera_centre, static_cast<float>(C.x()), static_cast<float>(C.y()),
               static_cast<float>(C.z()));
  gl.Uniform3f(g.to_sun, static_cast<float>(std::cos(el) * std::cos(az)),
               static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(-std::sin(el)));
  gl.Uniform1f(g.light_level, static_cast<float>(m_lighting.level * m_exposure_gain));
  gl.Uniform1f(g.seed, g.texture_seed);
  gl.Uniform1i(g.use_image, g.ground_texture != 0 ? 1 : 0);
  if (g.ground_texture != 0) {
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, g.ground_texture);
    gl.Uniform1i(g.ground_image, 0);
    gl.Uniform2f(g.image_scale, g.image_scale_u, g.image_scale_v);
    gl.Uniform1f(g.image_gain, g.image_gain_value);
  }
  gl.BindVertexArray(g.vao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3 * m_triangles);

  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.ReadPixels(0, 0, m_width, m_height, GL_RED, GL_UNSIGNED_BYTE, g.grey.data());
  gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl.ReadPixels(0, 0, m_width, m_height, GL_RED, GL_FLOAT, g.range.data());
  gl.ReadBuffer(GL_COLOR_ATTACHMENT2);
  gl.ReadPixels(0, 0, m_width, m_height, GL_RED_INTEGER, GL_INT, g.object.data());
  gl.ReadBuffer(GL_COLOR_ATTACHMENT3);
  gl.ReadPixels(0, 0, m_width, m_height, GL_RED_INTEGER, GL_INT, g.triangle.data());
  if (gl.GetError() != GL_NO_ERROR)
    return MakeError(ErrorCode::kUnsupported, "OpenGL error in Render");

  // GL rows run bottom-up; palace's top-down.
  out->grey_u8.create(m_height, m_width, CV_8UC1);
  out->range_m.create(m_height, m_width, CV_32FC1);
  out->object_id.create(m_height, m_width, CV_32SC1);
  out->triangle_id.create(m_height, m_width, CV_32SC1);
  out->point_ned.release();
  const auto w = static_cast<std::size_t>(m_width);
  for (int y = 0; y < m_height; ++y) {
    const std::size_t src = static_cast<std::size_t>(m_height - 1 - y) * w;
    std::copy_n(g.grey.data() + src, w, out->grey_u8.ptr<unsigned char>(y));
    std::copy_n(g.object.data() + src, w, out->object_id.ptr<int>(y));
    std::copy_n(g.triangle.data() + src, w, out->triangle_id.ptr<int>(y));
    float* range_row = out->range_m.ptr<float>(y);
    for (std::size_t x = 0; x < w; ++x) {
      const float r = g.range[src + x];
      range_row[x] = r >= 0.5f * kSkyRange ? std::numeric_limits<float>::infinity() : r;
    }
  }
  return Status::Ok();
}

}  // namespace palace::sim
