// Levels of detail of one tree (issue 14), GL-free. Every level shares the full tree's
// skeleton and skin: each bark vertex is a vertex of the full bark mesh (same segment, weight,
// position, normal, uv), and the leaves of every level are `Leaves` on the same skeleton, so
// the renderer and the glTF skin draw a level exactly as they draw the full tree (pass
// `level.bark` as the bark mesh and `level.leaf_tree()` / `level.leaves` with
// `level.leaf_model` as the leaves).
//
//   level 0  the full tree (build_bark_mesh + every leaf)
//   level 1  40 % of the full triangles: branches thinner than half a pixel at the level's
//            switching distance dropped, the rest of the bark simplified by meshoptimizer
//            to 40 % (or 1 px of error), a share of the leaves kept and grown so that the
//            leaf area stays the same (the leaves take what the bark leaves of the 40 %)
//   level 2  at most 20 % (3-11 % for the presets): more branches dropped, the bark
//            simplified to 20 %, and the leaves of each cluster (a run of leaf-bearing
//            segments of one branch; one segment each unless that would pass the budget)
//            replaced by one card of crossed quads skinned to the cluster's middle segment,
//            textured with an image of a cluster's full-detail leaves (baked by the
//            renderer: render/lod_bake.h)
// The ratios are ez-tree v2's (LOD1 40 %, LOD2 20 % of the triangles), the same for every
// species: the leaves dominate every preset's triangles, so one rule fits all of them.
//
// Switching: a level is used where the tree's height projects to fewer than
// `LodOptions::switch_height_px[level - 1]` pixels on a screen of `screen_height_px` rows and
// `fov_deg` vertical field of view; lod_switch_distance turns that into metres. Those heights
// were chosen from the image error measured at the switching distance
// (tests/gl/lod_gltest.cpp, bench/results/lod.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "treesway/core/math.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/skeleton.h"

namespace treesway {

/// Levels including the full one (0, 1, 2).
constexpr int kLodLevels = 3;

/// Tree height in pixels below which level 1 and level 2 take over: the switching heights
/// chosen from the image error measured at them (tests/gl/lod_gltest.cpp, bench/results/lod.md).
/// The one source of these numbers: LodOptions::switch_height_px (the meshes, the glTF export's
/// MSFT_screencoverage) and the renderer's render::LodOptions::lod1_px / lod2_px default to them.
inline constexpr std::array<float, kLodLevels - 1> kLodSwitchHeightPx{280.0f, 120.0f};

struct LodOptions {
  /// Share of the full tree's triangles (bark + leaves) that levels 1 and 2 aim at (level 2:
  /// at most; its cards are one per leaf-bearing segment at the finest).
  std::array<float, 2> triangle_ratio{0.40f, 0.20f};
  /// Tree height in pixels below which level 1 and level 2 are drawn (see lod_switch_distance).
  std::array<float, 2> switch_height_px = kLodSwitchHeightPx;
  float fov_deg = 40.0f;        ///< vertical field of view the switching heights refer to
  int screen_height_px = 1080;  ///< screen rows the switching heights refer to
  /// A branch whose base diameter projects below this many pixels at the level's switching
  /// distance is dropped with everything growing from it (its leaves stay).
  float min_branch_px = 0.5f;
  /// Largest surface error meshoptimizer may make on the bark, in pixels at the switching
  /// distance (it stops at whichever comes first: this error or triangle_ratio of the bark
  /// left after dropping the thin branches).
  float max_bark_error_px = 1.0f;
  /// Level 2: segments of one branch gathered into one leaf cluster (one card), 1..64; 0 =
  /// the fewest (1, 2, 4, ...) whose cards fit the level's triangles left after the bark.
  int cluster_segments = 0;
  /// Level 2: card size over the extent of its cluster's leaves (>= 1 covers them all).
  float card_scale = 1.25f;
};

/// Checks the options (InputError naming the field and the allowed range).
void validate(const LodOptions& options);

/// One level of detail.
struct LodLevel {
  int level = 0;
  /// Bark: a subset of the full bark mesh's vertices (kept as they are, skin included),
  /// re-indexed; triangles counter-clockwise as in the full mesh.
  Mesh bark;
  /// The leaves drawn at this level, on the full skeleton: the full leaves (level 0), a grown
  /// subset of them (level 1) or the cluster cards (level 2: each card is a "leaf" of the
  /// card model, at the cluster's base, blade along the cluster, sized to it).
  Leaves leaves;
  /// Per entry of `leaves`: the full tree's leaf it stands for (level 2: its cluster's first
  /// member), e.g. to find the glTF joint that carries it.
  std::vector<uint32_t> source_leaf;
  /// The leaf model for `leaves`: the species' leaf (levels 0, 1) or the card (level 2: two
  /// crossed quads, v = 0 at the cluster's base, v = 1 at its tip).
  Mesh leaf_model;
  bool cards = false;                ///< leaves are cluster cards (use the baked card texture)
  float card_aspect = 0.0f;          ///< level 2: card width / length (the card model's aspect)
  float switch_distance_m = 0.0f;    ///< drawn from this eye distance on (0 for level 0)
  float min_branch_radius_m = 0.0f;  ///< branches thinner than this at their base were dropped
  float bark_error_m = 0.0f;         ///< meshoptimizer's reported surface error (m)
  size_t bark_triangles = 0;
  size_t leaf_triangles = 0;
  size_t triangles() const { return bark_triangles + leaf_triangles; }
  /// One side of every leaf or card quad (m^2), before the texture's outline.
  double leaf_area_m2 = 0.0;
  /// Leaves of the full tree this level's leaves stand for (cards: their clusters' members).
  size_t leaves_represented = 0;
  /// `leaves` on `skeleton` as a Tree (what Renderer::add_species and build_leaf_mesh take).
  Tree leaf_tree(const Skeleton& skeleton) const;
};

/// A leaf cluster of level 2: the leaves of `segment_count` consecutive segments of one branch.
struct LodCluster {
  int32_t branch = 0;
  int32_t first_segment = 0, segment_count = 0;
  int32_t card_segment = 0;    ///< the segment the card is skinned to (the middle of the run)
  std::vector<uint32_t> leaves;  ///< members (indices into Tree::leaves)
  /// The card's frame in the tree frame (rest pose): origin at the cluster's base on its
  /// axis, +y along the cluster, +z the card's face normal; `length` x `width` metres.
  Vec3 origin{0.0f};
  Quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  float length = 0.0f, width = 0.0f;
};

struct TreeLods {
  std::array<LodLevel, kLodLevels> levels;
  std::vector<LodCluster> clusters;  ///< level 2's cards, in card order
  /// The cluster the card texture is baked from (the one with the median leaf count).
  size_t template_cluster = 0;
  LodOptions options;
};

/// Distance (m) from the eye at which `level` (1 or 2) takes over: where a tree `height_m`
/// tall projects to options.switch_height_px[level - 1] pixels. 0 for level 0.
float lod_switch_distance(float height_m, int level, const LodOptions& options = {});
/// The level to draw at eye distance `distance_m` (0, 1 or 2; monotonic in the distance).
int lod_level_at(float height_m, float distance_m, const LodOptions& options = {});
/// Height of a tree (m): its highest segment tip above its base.
float tree_height(const Tree& tree);

/// Whether this build can make LOD meshes: false in a build without meshoptimizer (the
/// browser build), where build_tree_lods throws RuntimeError.
bool lod_meshes_available();

/// Builds levels 0..2 of `tree` from its full bark mesh (build_bark_mesh of its skeleton)
/// and its leaf model (build_leaf_model). Deterministic: the same inputs give the same
/// bytes. Throws RuntimeError in a build without meshoptimizer (the browser build).
TreeLods build_tree_lods(const Tree& tree, const Mesh& full_bark, const Mesh& leaf_model,
                         const LodOptions& options = {});

/// The card model of level 2: two crossed quads (the leaf model frame of skeleton.h, blade
/// along +y from 0 to 1, width `aspect`), u across, v along.
Mesh build_card_model(float aspect);

}  // namespace treesway
