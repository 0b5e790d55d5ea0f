// The renderer's procedural textures come from the library's one GL-free generator,
// treesway/io/textures.h (make_leaf_textures, make_bark_textures).
#pragma once

#include "treesway/io/textures.h"
