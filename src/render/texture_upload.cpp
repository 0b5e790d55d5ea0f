// Images into GL textures (alpha-preserving mipmaps for cut-outs) and texture buffers
// (render/texture_upload.h).
#include "render/texture_upload.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "treesway/core/error.h"

namespace treesway::render {
namespace {

// Share of texels whose alpha, scaled by `scale`, reaches the cut-off 0.5.
double alpha_coverage(const std::vector<uint8_t>& px, double scale) {
  size_t n = 0, total = px.size() / 4;
  for (size_t i = 3; i < px.size(); i += 4) n += static_cast<double>(px[i]) * scale >= 127.5;
  return total ? static_cast<double>(n) / static_cast<double>(total) : 0.0;
}

}  // namespace

// Uploads an image with its mipmaps. With `cutout` (alpha-tested leaves) the mipmaps are made
// on the CPU with their alpha rescaled so that each level covers as much as the full image
// (Castano 2010, "Computing Alpha Mipmaps"): box-filtered alpha of thin needles and serrate
// margins would otherwise fall below the cut-off, and distant leaves would vanish.
gl::Texture upload_texture(const Image& img, bool repeat, bool cutout) {
  gl::Texture t = gl::Texture::generate();
  glBindTexture(GL_TEXTURE_2D, t.get());
  // Our images run top to bottom; GL's v = 0 is the first row uploaded, so flip while
  // uploading: v = 0 is then the image's bottom row (the leaf's stalk).
  TREESWAY_CHECK(img.channels == 3 || img.channels == 4, "texture channels " + std::to_string(img.channels));
  std::vector<uint8_t> flipped(img.pixels.size());
  const size_t row = static_cast<size_t>(img.width) * static_cast<size_t>(img.channels);
  for (int y = 0; y < img.height; ++y)
    std::memcpy(&flipped[static_cast<size_t>(y) * row], img.at(0, img.height - 1 - y), row);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const GLint internal = img.channels == 4 ? GL_RGBA8 : GL_RGB8;
  const GLenum format = img.channels == 4 ? GL_RGBA : GL_RGB;
  glTexImage2D(GL_TEXTURE_2D, 0, internal, img.width, img.height, 0, format, GL_UNSIGNED_BYTE, flipped.data());
  if (cutout && img.channels == 4) {
    const double want = alpha_coverage(flipped, 1.0);
    std::vector<uint8_t> level = flipped;
    int w = img.width, h = img.height;
    for (int l = 1; w > 1 || h > 1; ++l) {
      const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
      std::vector<uint8_t> next(static_cast<size_t>(nw) * nh * 4);
      for (int y = 0; y < nh; ++y)
        for (int x = 0; x < nw; ++x)
          for (int c = 0; c < 4; ++c) {
            int sum = 0;
            for (int k = 0; k < 4; ++k) {
              const int sx = std::min(w - 1, 2 * x + (k & 1)), sy = std::min(h - 1, 2 * y + (k >> 1));
              sum += level[(static_cast<size_t>(sy) * w + sx) * 4 + c];
            }
            next[(static_cast<size_t>(y) * nw + x) * 4 + c] = static_cast<uint8_t>((sum + 2) / 4);
          }
      // The alpha scale that restores the coverage, by bisection (coverage grows with it).
      double lo = 1.0, hi = 8.0;
      if (alpha_coverage(next, 1.0) < want) {
        for (int it = 0; it < 12; ++it) {
          const double mid = 0.5 * (lo + hi);
          (alpha_coverage(next, mid) < want ? lo : hi) = mid;
        }
        for (size_t i = 3; i < next.size(); i += 4) next[i] = static_cast<uint8_t>(std::min(255.0, next[i] * hi + 0.5));
      }
      glTexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, nw, nh, 0, GL_RGBA, GL_UNSIGNED_BYTE, next.data());
      level.swap(next);
      w = nw;
      h = nh;
    }
  } else {
    glGenerateMipmap(GL_TEXTURE_2D);
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  return t;
}


void TextureBuffer::create() {
  buffer = gl::Buffer::generate();
  texture = gl::Texture::generate();
}

void TextureBuffer::upload(const std::vector<Vec4>& data) {
  const size_t bytes = std::max<size_t>(data.size(), 1) * sizeof(Vec4);
  glBindBuffer(GL_TEXTURE_BUFFER, buffer.get());
  if (bytes > capacity) {
    capacity = bytes;
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_DYNAMIC_DRAW);
    glBindTexture(GL_TEXTURE_BUFFER, texture.get());
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, buffer.get());
  } else {
    // Orphan the old storage so the driver need not wait for frames still reading it.
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(capacity), nullptr, GL_DYNAMIC_DRAW);
  }
  if (!data.empty())
    glBufferSubData(GL_TEXTURE_BUFFER, 0, static_cast<GLsizeiptr>(data.size() * sizeof(Vec4)), data.data());
}

}  // namespace treesway::render
