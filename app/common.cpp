#include "common.h"

#include <cstdlib>

#include "treesway/core/error.h"

namespace treesway::app {

void add_tree_options(CLI::App* cmd, TreeSource& src) {
  auto* p = cmd->add_option("--preset", src.preset, "Species preset (see 'treesway presets')");
  auto* t = cmd->add_option("--tree", src.tree_file, "Tree description file (TOML, docs/tree-format.md)");
  p->excludes(t);
  cmd->add_option("--seed", src.seed, "Random seed: the same seed gives the same tree")->capture_default_str();
}

TreeParams TreeSource::load() const {
  if (!tree_file.empty()) return load_tree_file(tree_file);
  return load_preset(preset.empty() ? kDefaultPreset : preset);
}

std::string TreeSource::label() const {
  if (!tree_file.empty()) return tree_file;
  return "preset " + (preset.empty() ? std::string(kDefaultPreset) : preset);
}

void add_scene_options(CLI::App* cmd, SceneSource& src) {
  auto* s = cmd->add_option("--scene", src.scene_file, "Scene file (TOML, docs/scene-format.md)");
  auto* p = cmd->add_option("--preset", src.preset, "One tree of this preset species in default wind");
  s->excludes(p);
  cmd->add_option("--seed", src.seed, "Tree seed for --preset")->capture_default_str();
}

SceneDesc SceneSource::load(const Limits& limits) const {
  SceneDesc desc = !scene_file.empty() ? load_scene_file(scene_file, limits)
                                       : scene_from_preset(preset.empty() ? kDefaultPreset : preset, seed);
  desc.sim.kernels = sway_kernels_from_environment();
  return desc;
}

SwayIsa sway_kernels_from_environment() {
  const char* env = std::getenv("TREESWAY_SIMD");
  return parse_sway_isa(env ? env : "", "TREESWAY_SIMD");
}

void add_limit_options(CLI::App* cmd, Limits& limits) {
  cmd->add_option("--max-segments", limits.max_segments, "Largest tree allowed, in segments")->capture_default_str();
  cmd->add_option("--max-leaves", limits.max_leaves, "Most leaves allowed per tree")->capture_default_str();
  cmd->add_option("--max-trees", limits.max_trees, "Most trees allowed in a scene")->capture_default_str();
  cmd->add_option("--max-frames", limits.max_frames, "Most frames / samples allowed")->capture_default_str();
  cmd->add_option("--max-image-side", limits.max_image_side, "Largest image width or height, pixels")
      ->capture_default_str();
  cmd->add_option("--max-points", limits.max_points, "Most chaos-game points")->capture_default_str();
}

}  // namespace treesway::app
