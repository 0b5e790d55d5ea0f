// Options shared by several commands: where the tree or scene comes from, the seed, limits.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "treesway/core/limits.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"

namespace treesway::app {

/// --preset NAME | --tree FILE, --seed N.
struct TreeSource {
  std::string preset;
  std::string tree_file;
  uint64_t seed = 1;
  /// The species the user named (default preset "spruce" when neither flag is given).
  TreeParams load() const;
  std::string label() const;  ///< "preset spruce" or the file path
};
void add_tree_options(CLI::App* cmd, TreeSource& src);

/// --scene FILE | --preset NAME (a one-tree scene in default wind), --seed N.
struct SceneSource {
  std::string scene_file;
  std::string preset;
  uint64_t seed = 1;
  SceneDesc load(const Limits& limits) const;
};
void add_scene_options(CLI::App* cmd, SceneSource& src);

/// The sway kernels TREESWAY_SIMD asks for (portable, avx2, avx512; unset or empty: the best
/// this machine has). All give the same motion; it is for speed comparisons and debugging.
/// Another value is an InputError (exit 2). SceneSource::load puts it into SceneDesc::sim.
SwayIsa sway_kernels_from_environment();

/// --max-segments, --max-leaves, --max-trees, --max-frames, --max-image-side, --max-points.
void add_limit_options(CLI::App* cmd, Limits& limits);

inline constexpr const char* kDefaultPreset = "spruce";

}  // namespace treesway::app
