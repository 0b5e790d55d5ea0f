#include "treesway/render/crown_fill.h"

#include <algorithm>
#include <cmath>

#include "treesway/core/error.h"

namespace treesway::render {

CrownFill crown_fill(const Image& image, int alpha_threshold, double upper_fraction) {
  if (image.channels != 4) throw InputError("crown fill needs an RGBA image (render with --background transparent)");
  require_range(alpha_threshold, 0, 254, "crown fill alpha threshold");
  require_range(upper_fraction, 0.01, 1.0, "crown fill upper fraction");
  CrownFill r;
  auto covered = [&](int x, int y) { return int(image.at(x, y)[3]) > alpha_threshold; };
  for (int y = 0; y < image.height && r.top < 0; ++y)
    for (int x = 0; x < image.width; ++x)
      if (covered(x, y)) {
        r.top = y;
        break;
      }
  if (r.top < 0) return r;
  for (int y = image.height - 1; y >= r.top && r.bottom < 0; --y)
    for (int x = 0; x < image.width; ++x)
      if (covered(x, y)) {
        r.bottom = y;
        break;
      }
  const int height = r.bottom - r.top + 1;
  const int last = r.top + std::max(1, int(std::lround(upper_fraction * double(height)))) - 1;
  for (int y = r.top; y <= last; ++y) {
    int lo = -1, hi = -1, n = 0;
    for (int x = 0; x < image.width; ++x)
      if (covered(x, y)) {
        if (lo < 0) lo = x;
        hi = x;
        ++n;
      }
    if (n == 0) continue;
    ++r.rows;
    r.covered += n;
    r.span += hi - lo + 1;
  }
  r.fill = r.span > 0 ? double(r.covered) / double(r.span) : 0.0;
  return r;
}

}  // namespace treesway::render
