// A species: the IFS maps, the trunk, leaves and wood. Documented field by field in
// docs/tree-format.md; every field has a unit, a default and an allowed range.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "treesway/core/limits.h"
#include "treesway/ifs/ifs.h"
#include "treesway/tree/appearance.h"
#include "treesway/tree/skeleton.h"
#include "treesway/tree/wood.h"

namespace treesway {

/// Leaves on the terminal branches (docs/tree-format.md, [leaves]).
struct LeafParams {
  int count = 0;                 ///< leaves per terminal branch; 0: use density
  float density = 20.0f;         ///< leaves per metre of terminal branch (when count = 0)
  float start = 0.2f;            ///< first leaf at this fraction of the branch (0 base .. 1 tip)
  float size = 0.08f;            ///< blade length, m
  float size_variation = 0.2f;   ///< +- fraction of size
  float aspect = 0.6f;           ///< blade width / length
  bool crossed = false;          ///< two crossed quads per leaf (needle tufts) instead of one
  float angle_deg = 50.0f;       ///< between the blade and the branch axis
  float angle_variation_deg = 15.0f;
  float phyllotaxis_deg = 137.5f;  ///< azimuth step from leaf to leaf around the branch
  float twist_variation_deg = 20.0f;  ///< random turn of the blade about its own length
  float tint_variation = 1.0f;   ///< scale of the per-leaf tint in [-1, 1]
  Vec3 color{0.22f, 0.45f, 0.12f};  ///< base leaf colour, linear RGB 0..1
  /// Fresh foliage mass per area of one leaf card, kg/m^2 (`leaves.areal_density`). A
  /// conifer's card stands for a whole needle shoot (needles several layers deep plus the
  /// shoot axis), so it weighs several times a broad leaf's blade. 0: use the scene's
  /// [sim] leaf_areal_density. Allowed [0, 5]. The beam solver adds it to the mass matrix.
  float areal_density = 0.0f;
  LeafShape shape = LeafShape::automatic;     ///< leaf texture (`leaves.shape`, appearance.h)
  LeafSeason season = LeafSeason::summer;     ///< leaf colours (`leaves.season`)
};

struct TreeParams {
  std::string name;         ///< species name ("spruce")
  std::string description;  ///< one line for `treesway presets`
  WoodParams wood;
  ifs::IfsParams ifs;       ///< pattern, depth, trunk, apex, branch maps
  LeafParams leaves;
  Vec3 bark_color{0.35f, 0.27f, 0.20f};  ///< linear RGB 0..1
  BarkPattern bark = BarkPattern::automatic;  ///< bark texture (`trunk.bark`, appearance.h)
};

struct PresetInfo {
  std::string name, description, path;
};

/// The presets shipped in presets/*.toml (source tree or installed share/treesway/presets).
std::vector<PresetInfo> list_presets();
/// Loads a preset by name. Unknown names are an InputError listing the known ones.
TreeParams load_preset(const std::string& name);
/// Loads a tree description file (TOML, docs/tree-format.md); errors name file:line and key.
/// Only a regular file of at most `max_file_bytes` is read (else an InputError naming it).
TreeParams load_tree_file(const std::string& path, size_t max_file_bytes = Limits{}.max_file_bytes);
/// Parses tree description text; `source_name` is used in error messages.
TreeParams parse_tree_params(const std::string& text, const std::string& source_name);

/// Grows the tree: deterministic IFS iteration into a skeleton, then leaves.
/// Throws InputError when the tree would exceed limits.max_segments / max_leaves.
Tree generate_tree(const TreeParams& params, uint64_t seed, const Limits& limits = {});

}  // namespace treesway
