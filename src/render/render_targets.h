// The renderer's offscreen targets (internal header): the multisampled frame it draws into and
// its single-sample resolve (read back and blitted), and the sun's shadow map.
#pragma once

#include "render/gl_handle.h"

namespace treesway::render {

/// A width x height multisampled colour + depth framebuffer (`samples` <= 1: single-sampled
/// renderbuffers) and the RGBA8 texture it resolves into.
struct FrameTargets {
  gl::Framebuffer msaa_fbo;
  gl::Renderbuffer msaa_color, msaa_depth;
  gl::Framebuffer resolve_fbo;
  gl::Texture resolve_color;

  FrameTargets() = default;
  /// Throws RuntimeError when GL cannot complete either framebuffer.
  FrameTargets(int width, int height, int samples);
};

/// A size x size depth texture with hardware comparison (sampler2DShadow) and its framebuffer.
struct ShadowTarget {
  gl::Texture texture;
  gl::Framebuffer fbo;

  ShadowTarget() = default;
  explicit ShadowTarget(int size);
};

}  // namespace treesway::render
