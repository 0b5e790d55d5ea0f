// The one headless GL context of a GL test process (tests/gl/*_gltest.cpp): creating contexts
// is slow on llvmpipe, so every test of a process shares it.
#pragma once

#include "treesway/render/egl_context.h"

namespace treesway::test {

inline render::EglContext& gl_context() {
  static render::EglContext ctx;
  return ctx;
}

}  // namespace treesway::test
