#include "palace/sim/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace palace::sim {

// OSMesa's interface, declared here rather than from <GL/osmesa.h>, which includes the
// legacy <GL/gl.h> that clashes with <GL/glcorearb.h>. Values from osmesa.h (Mesa 22).
namespace {
using OSMesaContext = struct osmesa_context*;
constexpr int kOsmesaFormat = 0x22;
constexpr int kOsmesaDepthBits = 0x30;
constexpr int kOsmesaStencilBits = 0x31;
constexpr int kOsmesaProfile = 0x33;
constexpr int kOsmesaCoreProfile = 0x34;
constexpr int kOsmesaContextMajorVersion = 0x36;
constexpr int kOsmesaContextMinorVersion = 0x37;

using OsmesaCreateContextAttribsFn = OSMesaContext (*)(const int*, OSMesaContext);
using OsmesaDestroyContextFn = void (*)(OSMesaContext);
using OsmesaMakeCurrentFn = unsigned char (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using OsmesaGetProcAddressFn = void* (*)(const char*);

using EglGetProcAddressFn = void* (*)(const char*);
using EglGetDisplayFn = EGLDisplay (*)(EGLNativeDisplayType);
using EglGetPlatformDisplayExtFn = EGLDisplay (*)(EGLenum, void*, const EGLint*);
using EglInitializeFn = EGLBoolean (*)(EGLDisplay, EGLint*, EGLint*);
using EglBindApiFn = EGLBoolean (*)(EGLenum);
using EglChooseConfigFn = EGLBoolean (*)(EGLDisplay, const EGLint*, EGLConfig*, EGLint, EGLint*);
using EglCreateContextFn = EGLContext (*)(EGLDisplay, EGLConfig, EGLContext, const EGLint*);
using EglDestroyContextFn = EGLBoolean (*)(EGLDisplay, EGLContext);
using EglMakeCurrentFn = EGLBoolean (*)(EGLDisplay, EGLSurface, EGLSurface, EGLContext);
using EglQueryStringFn = const char* (*)(EGLDisplay, EGLint);
using EglReleaseThreadFn = EGLBoolean (*)();

template <typename Fn>
Fn Symbol(void* library, const char* name) {
  return reinterpret_cast<Fn>(dlsym(library, name));
}

void* OpenLibrary(const std::vector<const char*>& names, std::string* tried) {
  for (const char* name : names) {
    if (void* handle = dlopen(name, RTLD_NOW | RTLD_LOCAL)) return handle;
    *tried += std::string(tried->empty() ? "" : "; ") + name + ": " + dlerror();
  }
  return nullptr;
}

}  // namespace

struct GlContext::Impl {
  // EGL
  void* egl_library = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext egl_context = EGL_NO_CONTEXT;
  EglMakeCurrentFn egl_make_current = nullptr;
  EglDestroyContextFn egl_destroy_context = nullptr;
  EglReleaseThreadFn egl_release_thread = nullptr;
  // OSMesa
  void* osmesa_library = nullptr;
  OSMesaContext osmesa_context = nullptr;
  OsmesaMakeCurrentFn osmesa_make_current = nullptr;
  OsmesaDestroyContextFn osmesa_destroy_context = nullptr;
  std::vector<unsigned char> osmesa_buffer;
  int width = 0, height = 0;

  ~Impl() {
    if (egl_context != EGL_NO_CONTEXT) {
      egl_make_current(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      egl_destroy_context(display, egl_context);
    }
    if (egl_release_thread != nullptr) egl_release_thread();
    // The display is not terminated: EGL displays are process-wide and shared by every
    // context, and eglTerminate unloads Mesa's driver while its per-thread state lives on.
    if (osmesa_context != nullptr) osmesa_destroy_context(osmesa_context);
    // The libraries stay loaded: Mesa registers atexit handlers and thread-local state that
    // unloading would leave dangling.
  }
};

namespace {

using LoadProc = void* (*)(const char*);

// Loads every PALACE_GL_FUNCTIONS entry; names the first one missing.
Status LoadFunctions(LoadProc load, GlFunctions* gl) {
#define PALACE_GL_LOAD(type, name)                                                         \
  gl->name = reinterpret_cast<type>(load("gl" #name));                                     \
  if (gl->name == nullptr) {                                                               \
    return MakeError(ErrorCode::kUnsupported, "GL function gl" #name " is not available"); \
  }
  PALACE_GL_FUNCTIONS(PALACE_GL_LOAD)
#undef PALACE_GL_LOAD
  return Status::Ok();
}

Status CreateEgl(GlContext::Impl* impl, GlFunctions* gl) {
  std::string tried;
  impl->egl_library = OpenLibrary({"libEGL.so.1", "libEGL.so"}, &tried);
  if (impl->egl_library == nullptr) return MakeError(ErrorCode::kUnsupported, tried);
  void* lib = impl->egl_library;
  const auto get_proc = Symbol<EglGetProcAddressFn>(lib, "eglGetProcAddress");
  const auto get_display = Symbol<EglGetDisplayFn>(lib, "eglGetDisplay");
  const auto initialize = Symbol<EglInitializeFn>(lib, "eglInitialize");
  const auto bind_api = Symbol<EglBindApiFn>(lib, "eglBindAPI");
  const auto choose_config = Symbol<EglChooseConfigFn>(lib, "eglChooseConfig");
  const auto create_context = Symbol<EglCreateContextFn>(lib, "eglCreateContext");
  const auto query_string = Symbol<EglQueryStringFn>(lib, "eglQueryString");
  impl->egl_make_current = Symbol<EglMakeCurrentFn>(lib, "eglMakeCurrent");
  impl->egl_destroy_context = Symbol<EglDestroyContextFn>(lib, "eglDestroyContext");
  impl->egl_release_thread = Symbol<EglReleaseThreadFn>(lib, "eglReleaseThread");
  if (!get_proc || !get_display || !initialize || !bind_api || !choose_config || !create_context ||
      !query_string || !impl->egl_make_current || !impl->egl_destroy_context) {
    return MakeError(ErrorCode::kUnsupported, "libEGL lacks a core EGL 1.4 entry point");
  }

  // Surfaceless Mesa first: it needs neither a display server nor /dev/dri.
  const auto get_platform_display =
      reinterpret_cast<EglGetPlatformDisplayExtFn>(get_proc("eglGetPlatformDisplayEXT"));
  EGLint major = 0, minor = 0;
  if (get_platform_display != nullptr) {
    impl->display =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (impl->display != EGL_NO_DISPLAY && !initialize(impl->display, &major, &minor)) {
      impl->display = EGL_NO_DISPLAY;
    }
  }
  if (impl->display == EGL_NO_DISPLAY) {
    impl->display = get_display(EGL_DEFAULT_DISPLAY);
    if (impl->display == EGL_NO_DISPLAY || !initialize(impl->display, &major, &minor)) {
      impl->display = EGL_NO_DISPLAY;
      return MakeError(ErrorCode::kUnsupported,
                       "no EGL display (tried the surfaceless Mesa platform and the default "
                       "display)");
    }
  }
  const char* extensions = query_string(impl->display, EGL_EXTENSIONS);
  if (extensions == nullptr || std::strstr(extensions, "EGL_KHR_surfaceless_context") == nullptr) {
    return MakeError(ErrorCode::kUnsupported, "the EGL display lacks EGL_KHR_surfaceless_context");
  }
  if (!bind_api(EGL_OPENGL_API)) {
    return MakeError(ErrorCode::kUnsupported, "EGL cannot bind the desktop OpenGL API");
  }
  // EGL_SURFACE_TYPE defaults to EGL_WINDOW_BIT, which the surfaceless platform never offers.
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!choose_config(impl->display, config_attribs, &config, 1, &count) || count < 1) {
    return MakeError(ErrorCode::kUnsupported, "EGL offers no desktop-OpenGL configuration");
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  impl->egl_context = create_context(impl->display, config, EGL_NO_CONTEXT, context_attribs);
  if (impl->egl_context == EGL_NO_CONTEXT) {
    return MakeError(ErrorCode::kUnsupported, "EGL cannot create an OpenGL 3.3 core context");
  }
  if (!impl->egl_make_current(impl->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl->egl_context)) {
    return MakeError(ErrorCode::kUnsupported, "eglMakeCurrent failed");
  }
  static EglGetProcAddressFn s_get_proc = nullptr;
  s_get_proc = get_proc;
  return LoadFunctions([](const char* name) { return s_get_proc(name); }, gl);
}

Status CreateOsmesa(GlContext::Impl* impl, GlFunctions* gl) {
  std::string tried;
  impl->osmesa_library = OpenLibrary({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, &tried);
  if (impl->osmesa_library == nullptr) return MakeError(ErrorCode::kUnsupported, tried);
  void* lib = impl->osmesa_library;
  const auto create = Symbol<OsmesaCreateContextAttribsFn>(lib, "OSMesaCreateContextAttribs");
  const auto get_proc = Symbol<OsmesaGetProcAddressFn>(lib, "OSMesaGetProcAddress");
  impl->osmesa_make_current = Symbol<OsmesaMakeCurrentFn>(lib, "OSMesaMakeCurrent");
  impl->osmesa_destroy_context = Symbol<OsmesaDestroyContextFn>(lib, "OSMesaDestroyContext");
  if (!create || !get_proc || !impl->osmesa_make_current || !impl->osmesa_destroy_context) {
    return MakeError(ErrorCode::kUnsupported, "libOSMesa lacks OSMesaCreateContextAttribs");
  }
  const int attribs[] = {kOsmesaFormat,
                         static_cast<int>(GL_RGBA),
                         kOsmesaDepthBits,
                         24,
                         kOsmesaStencilBits,
                         0,
                         kOsmesaProfile,
                         kOsmesaCoreProfile,
                         kOsmesaContextMajorVersion,
                         3,
                         kOsmesaContextMinorVersion,
                         3,
                         0};
  impl->osmesa_context = create(attribs, nullptr);
  if (impl->osmesa_context == nullptr) {
    return MakeError(ErrorCode::kUnsupported, "OSMesa cannot create an OpenGL 3.3 core context");
  }
  impl->osmesa_buffer.assign(
      static_cast<std::size_t>(impl->width) * static_cast<std::size_t>(impl->height) * 4, 0);
  if (!impl->osmesa_make_current(impl->osmesa_context, impl->osmesa_buffer.data(), GL_UNSIGNED_BYTE,
                                 impl->width, impl->height)) {
    return MakeError(ErrorCode::kUnsupported, "OSMesaMakeCurrent failed");
  }
  static OsmesaGetProcAddressFn s_get_proc = nullptr;
  s_get_proc = get_proc;
  return LoadFunctions([](const char* name) { return s_get_proc(name); }, gl);
}

}  // namespace

const char* ToString(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto:
      return "auto";
    case GlBackend::kEgl:
      return "egl";
    case GlBackend::kOsmesa:
      return "osmesa";
  }
  return "auto";
}

Expected<GlBackend> ParseGlBackend(const std::string& text) {
  if (text == "auto") return GlBackend::kAuto;
  if (text == "egl") return GlBackend::kEgl;
  if (text == "osmesa") return GlBackend::kOsmesa;
  return MakeError(ErrorCode::kInvalidArgument,
                   "GL backend '" + text + "': expected auto, egl or osmesa");
}

Expected<std::unique_ptr<GlContext>> GlContext::Create(GlBackend backend, int width_px,
                                                       int height_px) {
  if (width_px < 1 || height_px < 1 || width_px > 16384 || height_px > 16384) {
    return MakeError(ErrorCode::kInvalidArgument, "GL context size " + std::to_string(width_px) +
                                                      "x" + std::to_string(height_px) +
                                                      " is outside 1..16384");
  }
  if (backend == GlBackend::kAuto) {
    if (const char* env = std::getenv("PALACE_GL_BACKEND"); env != nullptr && *env != '\0') {
      auto parsed = ParseGlBackend(env);
      if (!parsed) return parsed.error().WithContext("PALACE_GL_BACKEND");
      backend = *parsed;
    }
  }
  std::string failures;
  for (GlBackend candidate : {GlBackend::kEgl, GlBackend::kOsmesa}) {
    if (backend != GlBackend::kAuto && backend != candidate) continue;
    std::unique_ptr<GlContext> context(new GlContext());
    context->m_impl = std::make_unique<Impl>();
    context->m_impl->width = width_px;
    context->m_impl->height = height_px;
    context->m_backend = candidate;
    const Status made = candidate == GlBackend::kEgl
                            ? CreateEgl(context->m_impl.get(), &context->m_gl)
                            : CreateOsmesa(context->m_impl.get(), &context->m_gl);
    if (made) {
      const auto* renderer = context->m_gl.GetString(GL_RENDERER);
      const auto* version = context->m_gl.GetString(GL_VERSION);
      context->m_renderer = renderer ? reinterpret_cast<const char*>(renderer) : "";
      context->m_version = version ? reinterpret_cast<const char*>(version) : "";
      return context;
    }
    failures += std::string(failures.empty() ? "" : "; ") + ToString(candidate) + ": " +
                made.error().message;
  }
  return MakeError(ErrorCode::kUnsupported,
                   "no headless OpenGL 3.3 context (" + failures +
                       "); install libegl-mesa0 or libosmesa6 (scripts/install-deps.sh)");
}

GlContext::~GlContext() = default;

Status GlContext::MakeCurrent() {
  if (m_backend == GlBackend::kEgl) {
    if (!m_impl->egl_make_current(m_impl->display, EGL_NO_SURFACE, EGL_NO_SURFACE,
                                  m_impl->egl_context)) {
      return MakeError(ErrorCode::kUnsupported, "eglMakeCurrent failed");
    }
    return Status::Ok();
  }
  if (!m_impl->osmesa_make_current(m_impl->osmesa_context, m_impl->osmesa_buffer.data(),
                                   GL_UNSIGNED_BYTE, m_impl->width, m_impl->height)) {
    return MakeError(ErrorCode::kUnsupported, "OSMesaMakeCurrent failed");
  }
  return Status::Ok();
}

}  // namespace palace::sim
