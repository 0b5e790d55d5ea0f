// Images into GL textures, and the growable texture buffers of per-frame data (internal header).
#pragma once

#include <cstddef>
#include <vector>

#include "render/gl_handle.h"
#include "treesway/core/image.h"
#include "treesway/core/math.h"

namespace treesway::render {

/// Uploads an image (3 or 4 channels, top row first) as a mipmapped 2D texture, flipped so that
/// v = 0 is its bottom row. `repeat`: wrap, else clamp. With `cutout` (alpha-tested leaves) the
/// mipmaps keep the full image's alpha coverage (Castano 2010, "Computing Alpha Mipmaps").
gl::Texture upload_texture(const Image& img, bool repeat, bool cutout = false);

/// A growable GL buffer viewed as an RGBA32F texture buffer (samplerBuffer in GLSL).
struct TextureBuffer {
  gl::Buffer buffer;
  gl::Texture texture;
  size_t capacity = 0;  // bytes
  void create();
  /// Replaces the contents (orphaning the old storage; it grows when `data` does not fit).
  void upload(const std::vector<Vec4>& data);
};

}  // namespace treesway::render
