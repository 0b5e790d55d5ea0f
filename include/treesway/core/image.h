// 8-bit images for textures, screenshots and frames, and their PNG encoding. GL-free: the
// renderer uploads them, the glTF and OBJ writers embed them. Rows run top to bottom (as in PNG).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace treesway {

struct Image {
  int width = 0, height = 0;
  int channels = 4;              ///< 1 (grey), 3 (RGB) or 4 (RGBA)
  std::vector<uint8_t> pixels;   ///< width * height * channels bytes, rows top to bottom

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(static_cast<size_t>(w) * h * c, 0) {}
  uint8_t* at(int x, int y) { return &pixels[(static_cast<size_t>(y) * width + x) * channels]; }
  const uint8_t* at(int x, int y) const { return &pixels[(static_cast<size_t>(y) * width + x) * channels]; }
  bool empty() const { return pixels.empty(); }
};

/// Reads a PNG (or JPEG/TGA/BMP, whatever stb_image reads) as RGBA. An unreadable, missing or
/// malformed file is an InputError naming it and `what` ("--leaf-texture").
Image load_image_rgba(const std::filesystem::path& path, const std::string& what);
/// Writes a PNG atomically (temp file + rename). Throws RuntimeError naming the path.
void write_png(const std::filesystem::path& path, const Image& image);
/// PNG bytes in memory (deterministic: the same image gives the same bytes).
std::string encode_png(const Image& image);

}  // namespace treesway
