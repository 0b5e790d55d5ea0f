// The renderer's images are the library's GL-free ones (core/image.h); these names stay for
// code written against treesway::render.
#pragma once

#include "treesway/core/image.h"

namespace treesway::render {

using treesway::encode_png;
using treesway::Image;
using treesway::load_image_rgba;
using treesway::write_png;

}  // namespace treesway::render
