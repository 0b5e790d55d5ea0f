#include "treesway/core/image.h"

// stb is compiled once in the library (src/core/stb_impl.cpp); only its declarations here.
#include <stb_image.h>
#include <stb_image_write.h>

#include <system_error>

#include "treesway/core/atomic_file.h"
#include "treesway/core/error.h"

namespace treesway {

Image load_image_rgba(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(what + " " + path.string() + ": no such file (a PNG image is expected)");
  int w = 0, h = 0, c = 0;
  unsigned char* data = stbi_load(path.string().c_str(), &w, &h, &c, 4);
  if (!data)
    throw InputError(what + " " + path.string() + ": cannot read it as an image (" + stbi_failure_reason() +
                     "); a PNG with an alpha channel is expected");
  Image img(w, h, 4);
  std::copy(data, data + static_cast<size_t>(w) * h * 4, img.pixels.begin());
  stbi_image_free(data);
  if (w < 2 || h < 2 || w > 8192 || h > 8192)
    throw InputError(what + " " + path.string() + ": " + std::to_string(w) + "x" + std::to_string(h) +
                     " pixels; allowed is 2..8192 per side");
  return img;
}

namespace {
void append_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}
}  // namespace

std::string encode_png(const Image& image) {
  TREESWAY_CHECK(image.width > 0 && image.height > 0 && (image.channels == 1 || image.channels == 3 || image.channels == 4),
                 "bad image " + std::to_string(image.width) + "x" + std::to_string(image.height));
  std::string out;
  if (!stbi_write_png_to_func(append_bytes, &out, image.width, image.height, image.channels, image.pixels.data(),
                              image.width * image.channels))
    throw RuntimeError("PNG encoding failed");
  return out;
}

void write_png(const std::filesystem::path& path, const Image& image) { write_file_atomic(path, encode_png(image)); }

}  // namespace treesway
