// Scene files (docs/scene-format.md): a TOML file of trees ([[tree]] tables and / or a
// [forest] grid), wind ([wind]), solver ([sim]) and sway level of detail ([lod]), read into
// the SceneDesc a Scene is built from (treesway/sim/scene.h).
#pragma once

#include <string>

#include "treesway/core/limits.h"
#include "treesway/sim/scene.h"

namespace treesway {

/// Loads a scene file (TOML); errors name file:line and key. Tree files a scene names are
/// found relative to the scene file; `limits` caps the file size (max_file_bytes) and the
/// number of trees (max_trees).
SceneDesc load_scene_file(const std::string& path, const Limits& limits = {});

}  // namespace treesway
