#include "treesway/render/egl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "treesway/core/error.h"

namespace treesway::render {

namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(e);
  }
}

[[noreturn]] void fail(const std::string& what) {
  throw RuntimeError("headless OpenGL: " + what + " (" + egl_error_name(eglGetError()) +
                     "); EGL with OpenGL 3.3 core is needed (Mesa's llvmpipe provides it without a GPU)");
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

}  // namespace

struct EglContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

EglContext::EglContext() : impl_(std::make_unique<Impl>()) {
  // $TREESWAY_EGL_DEVICE=N picks EGL device N (EGL_EXT_device_enumeration order; on a GPU
  // machine with Mesa installed too, Mesa's surfaceless platform would otherwise win and give
  // llvmpipe). Without it, prefer a display that needs no window system: Mesa's surfaceless
  // platform, else the first EGL device (NVIDIA's headless path), else the default display.
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (const char* want = std::getenv("TREESWAY_EGL_DEVICE"); want && *want) {
    char* end = nullptr;
    const long index = std::strtol(want, &end, 10);
    if (*end != '\0' || index < 0 || index > 63)
      throw RuntimeError(std::string("TREESWAY_EGL_DEVICE='") + want + "': an EGL device index 0..63 is expected");
    if (!has_extension(client_ext, "EGL_EXT_platform_device"))
      throw RuntimeError("TREESWAY_EGL_DEVICE is set but this EGL has no EGL_EXT_platform_device");
    EGLDeviceEXT devices[64];
    EGLint count = 0;
    if (!eglQueryDevicesEXT(64, devices, &count) || index >= count)
      throw RuntimeError("TREESWAY_EGL_DEVICE=" + std::to_string(index) + ": this EGL lists " + std::to_string(count) +
                         " devices (0.." + std::to_string(count - 1) + ")");
    impl_->display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[index], nullptr);
    if (impl_->display == EGL_NO_DISPLAY) fail("no display for EGL device " + std::to_string(index));
  }
  if (impl_->display == EGL_NO_DISPLAY && has_extension(client_ext, "EGL_MESA_platform_surfaceless"))
    impl_->display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (impl_->display == EGL_NO_DISPLAY && has_extension(client_ext, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[8];
    EGLint count = 0;
    if (eglQueryDevicesEXT(8, devices, &count) && count > 0)
      impl_->display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
  }
  if (impl_->display == EGL_NO_DISPLAY) impl_->display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (impl_->display == EGL_NO_DISPLAY) fail("no EGL display");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(impl_->display, &major, &minor)) fail("eglInitialize failed");
  if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(OpenGL) failed");

  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n_configs = 0;
  // Surfaceless contexts need no config (EGL_KHR_no_config_context); use one when offered.
  eglChooseConfig(impl_->display, config_attribs, &config, 1, &n_configs);
  if (n_configs == 0) config = nullptr;

  for (const auto& [maj, min] : std::vector<std::pair<int, int>>{{4, 5}, {3, 3}}) {
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, maj, EGL_CONTEXT_MINOR_VERSION, min,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    impl_->context = eglCreateContext(impl_->display, config, EGL_NO_CONTEXT, ctx_attribs);
    if (impl_->context != EGL_NO_CONTEXT) break;
  }
  if (impl_->context == EGL_NO_CONTEXT) {
    eglTerminate(impl_->display);
    fail("could not create an OpenGL 4.5 or 3.3 core context");
  }
  make_current();
}

EglContext::~EglContext() {
  if (!impl_) return;
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (impl_->context != EGL_NO_CONTEXT) eglDestroyContext(impl_->display, impl_->context);
  // eglTerminate is left out on purpose: the display is shared process-wide, and another
  // context (a second renderer, a test fixture) may still be using it.
}

void EglContext::make_current() {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
    fail("eglMakeCurrent failed");
}

std::string EglContext::description() const {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string("OpenGL ") + (version ? version : "?") + " on " + (renderer ? renderer : "?");
}

}  // namespace treesway::render
