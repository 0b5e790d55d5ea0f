// A headless OpenGL context on EGL: no display, no window. On a machine without a GPU Mesa's
// software rasterizer (llvmpipe) serves it, so CI renders for real; with a GPU the vendor's
// EGL does. Rendering goes into framebuffer objects the Renderer owns.
#pragma once

#include <memory>
#include <string>

namespace treesway::render {

class EglContext {
 public:
  /// Creates a surfaceless OpenGL core context (4.5, falling back to 3.3) and makes it
  /// current on the calling thread. $TREESWAY_EGL_DEVICE=N uses EGL device N (e.g. the
  /// NVIDIA GPU where Mesa is installed too); unset, Mesa's surfaceless platform comes first,
  /// then the first EGL device. Throws RuntimeError naming what failed.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void make_current();
  /// "OpenGL 4.5 (Mesa llvmpipe ...)": version and renderer strings, for logs and benchmarks.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace treesway::render
