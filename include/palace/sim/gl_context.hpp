// A headless OpenGL 3.3+ core context for the simulator's renderer: no display, no window.
//
// Backends, chosen at run time (the simulator links no GL library, so the flight code and a
// machine without GL are unaffected):
//   EGL     Mesa's surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA), or EGL_DEFAULT_DISPLAY
//           as a fallback; uses a GPU where Mesa has one, llvmpipe otherwise.
//   OSMesa  Mesa's off-screen software renderer (libOSMesa), when EGL is unavailable.
// kAuto tries EGL, then OSMesa; the environment variable PALACE_GL_BACKEND (egl, osmesa)
// overrides kAuto. GL functions are loaded through the backend's GetProcAddress into
// GlFunctions, so the same rendering code runs on both.
// Rendering goes into framebuffer objects the caller creates; the context has no default
// framebuffer worth drawing into.
#pragma once

#include <GL/glcorearb.h>

#include <memory>
#include <string>

#include "palace/core/expected.hpp"

namespace palace::sim {

enum class GlBackend { kAuto, kEgl, kOsmesa };

// "auto", "egl", "osmesa".
const char* ToString(GlBackend backend);
// Parses "auto", "egl" or "osmesa"; kInvalidArgument names the bad value.
Expected<GlBackend> ParseGlBackend(const std::string& text);

// The GL entry points palace uses, loaded from the current backend.
#define PALACE_GL_FUNCTIONS(X)                                 \
  X(PFNGLGETSTRINGPROC, GetString)                             \
  X(PFNGLGETERRORPROC, GetError)                               \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                         \
  X(PFNGLVIEWPORTPROC, Viewport)                               \
  X(PFNGLCLEARCOLORPROC, ClearColor)                           \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                           \
  X(PFNGLCLEARPROC, Clear)                                     \
  X(PFNGLENABLEPROC, Enable)                                   \
  X(PFNGLDISABLEPROC, Disable)                                 \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                             \
  X(PFNGLFINISHPROC, Finish)                                   \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                         \
  X(PFNGLREADPIXELSPROC, ReadPixels)                           \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                 \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)           \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)   \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)               \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)         \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)               \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)         \
  X(PFNGLCREATESHADERPROC, CreateShader)                       \
  X(PFNGLDELETESHADERPROC, DeleteShader)                       \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                       \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                     \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                         \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)               \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                     \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                     \
  X(PFNGLATTACHSHADERPROC, AttachShader)                       \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                         \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)             \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)           \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)           \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                     \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                           \
  X(PFNGLBUFFERDATAPROC, BufferData)                           \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)         \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                           \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                         \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                           \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                     \
  X(PFNGLCLEARBUFFERIVPROC, ClearBufferiv)                     \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                             \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                             \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                             \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                             \
  X(PFNGLGENTEXTURESPROC, GenTextures)                         \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                   \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                         \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                     \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                           \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                     \
  X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)

struct GlFunctions {
#define PALACE_GL_DECLARE(type, name) type name = nullptr;
  PALACE_GL_FUNCTIONS(PALACE_GL_DECLARE)
#undef PALACE_GL_DECLARE
};

class GlContext {
 public:
  // Creates a context and makes it current on the calling thread. width/height size the
  // OSMesa back buffer (EGL needs none); 1..16384. Fails with kUnsupported, naming what each
  // backend tried, when no backend works.
  static Expected<std::unique_ptr<GlContext>> Create(GlBackend backend = GlBackend::kAuto,
                                                     int width_px = 64, int height_px = 64);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread.
  Status MakeCurrent();

  GlBackend backend() const { return m_backend; }
  const GlFunctions& gl() const { return m_gl; }
  // GL_RENDERER and GL_VERSION strings, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& renderer() const { return m_renderer; }
  const std::string& version() const { return m_version; }

  struct Impl;

 private:
  GlContext() = default;
  GlBackend m_backend = GlBackend::kAuto;
  GlFunctions m_gl;
  std::string m_renderer;
  std::string m_version;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace palace::sim
