// Summary figures of a generated tree, in the words foresters use (treesway info).
#pragma once

#include <cstddef>

#include "treesway/tree/mesh.h"
#include "treesway/tree/skeleton.h"
#include "treesway/tree/tree_params.h"

namespace treesway {

struct TreeStats {
  size_t segments = 0, branches = 0, terminal_branches = 0, leaves = 0;
  size_t bark_vertices = 0, bark_triangles = 0, leaf_vertices = 0, leaf_triangles = 0;
  float height_m = 0.0f;       ///< highest point of bark or leaves above the trunk base
  float crown_width_m = 0.0f;  ///< mean of the x and y extents of the whole tree
  float dbh_m = 0.0f;          ///< trunk diameter at breast height (1.3 m above the base); 0 if shorter
  float total_branch_length_m = 0.0f;
  size_t memory_bytes = 0;     ///< skeleton + leaves + bark and leaf meshes as built
};

/// Breast height for DBH, m (the forestry convention in most countries).
inline constexpr float kBreastHeight = 1.3f;

/// Diameter of the trunk (branch 0) where it crosses z = height; 0 when it does not.
float trunk_diameter_at(const Skeleton& skeleton, float height);

/// The foliage in the figures ecologists use (docs/tree-format.md "Foliage of the presets").
struct FoliageStats {
  /// One-sided leaf area, m^2: each blade's real outline, the share of its card the species'
  /// outline covers (leaf_card_fill) times the card, card_fill * aspect * size^2 (a
  /// conifer's card: the silhouette of its needle shoot, needles and twig).
  double leaf_area_m2 = 0.0;
  /// Crown projection area, m^2: the convex hull of all leaves (stalks and blade tips)
  /// seen from above, the crown projection of forest mensuration.
  double crown_projected_area_m2 = 0.0;
  /// Crown leaf area index: leaf_area_m2 / crown_projected_area_m2 (0 without leaves).
  double crown_lai = 0.0;
};

/// Foliage figures of `tree`, whose leaf cards have width / length `leaf_aspect`
/// (TreeParams::leaves.aspect) and whose blade outline covers `card_fill` of its card
/// (leaf_card_fill of the species' leaf shape, in (0, 1]).
FoliageStats foliage_stats(const Tree& tree, float leaf_aspect, float card_fill);
/// The same for a tree grown from `params`: its aspect and its resolved leaf shape's fill.
FoliageStats foliage_stats(const Tree& tree, const TreeParams& params);

/// Figures for `tree` with the default mesh options (the crossed flag picks the leaf model).
TreeStats tree_stats(const Tree& tree, bool crossed_leaves, const BarkMeshOptions& bark = {});

}  // namespace treesway
