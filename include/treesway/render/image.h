// Forwarding header: images moved to the core module (treesway/core/image.h), which the file
// writers of io use as well as the renderer. Include that instead; these names stay for code
// written against render::Image.
#pragma once

#include "treesway/core/image.h"

namespace treesway::render {
using treesway::encode_png;
using treesway::Image;
using treesway::load_image_rgba;
using treesway::write_png;
}  // namespace treesway::render
