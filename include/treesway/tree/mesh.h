// Meshes built once in the rest pose. Every vertex knows its segment, so animation is only
// new segment frames per step (GPU skinning in the renderer, a glTF skin in the exporter).
// Builders report sizes first and then fill memory the caller owns (meshoptimizer's
// *Bound() + destination habit), so one routine fills a GPU buffer or a glTF buffer.
#pragma once

#include <cstdint>
#include <vector>

#include "treesway/core/math.h"
#include "treesway/core/no_zero_vector.h"
#include "treesway/tree/skeleton.h"

namespace treesway {

/// A bark vertex, 40 bytes. Skinned by two segments: `segment` with `weight` and its parent
/// segment (skeleton.parent[segment]) with 1 - weight; weight is 1 where there is no parent.
struct MeshVertex {
  Vec3 position;     ///< rest pose, tree frame (m)
  Vec3 normal;       ///< unit
  Vec2 uv;           ///< bark: u around the tube, v along it (BarkMeshOptions::uv_repeats_around)
  uint32_t segment;  ///< index into the skeleton
  float weight;      ///< weight of `segment`; the rest goes to its parent
};
static_assert(sizeof(MeshVertex) == 40, "MeshVertex is uploaded to the GPU as is");

/// The vertices of a mesh: a std::vector that does not zero new elements (core/no_zero_vector.h):
/// the mesh builders size the array and then write every vertex, and zeroing the tens of MB of
/// a full crown's leaf mesh first was a whole extra pass over memory, serial beside the parallel
/// fill (bench/results/tree.md run 7). Elements added by resize() are indeterminate until written.
using MeshVertices = NoZeroVector<MeshVertex>;

struct Mesh {
  MeshVertices vertices;
  std::vector<uint32_t> indices;  ///< triangles, counter-clockwise seen from outside
  size_t triangle_count() const { return indices.size() / 3; }
};

struct BarkMeshOptions {
  int radial_segments = 8;        ///< vertices around a ring at the trunk (fewer on thin twigs)
  int min_radial_segments = 3;    ///< on the thinnest branches
  /// Bark texture repeats around a branch (u runs 0 .. this). v runs along the branch by arc
  /// length over circumference times this, so texels stay square on trunk and twig alike.
  int uv_repeats_around = 1;
  /// Branch collar: a side branch's base swells by this fraction of its radius times
  /// (1 - its radius / the parent's) where it leaves its parent, and narrows to its own radius
  /// within about one parent radius beyond. 0: no collars.
  float collar_flare = 0.4f;
  int collar_rings = 3;               ///< extra rings that shape a collar, 0..16
  float collar_min_radius_m = 0.01f;  ///< branches thinner than this at the base get no collar
};

struct MeshSizes {
  size_t vertices = 0;
  size_t indices = 0;
};

/// One ring of a bark tube, as build_bark_mesh lays it out (for tests and tools): its
/// vertices are first_vertex .. first_vertex + radial, vertex k at angle 2 pi k / radial from
/// `x` about `axis` (the last one repeats the first with u = uv_repeats_around).
struct BarkRing {
  Vec3 center;            ///< rest pose, world (m)
  Vec3 axis;              ///< unit, along the tube toward the branch tip
  Vec3 x;                 ///< unit, perpendicular to axis: where u = 0
  float radius;           ///< m
  float slope;            ///< -dr/dl: the normals lean toward the tip by this
  float v;                ///< texture v of the whole ring
  uint32_t segment;       ///< as MeshVertex::segment
  float weight;           ///< as MeshVertex::weight
  uint32_t branch;        ///< the branch whose ring list this is
  uint32_t first_vertex;
  uint16_t radial;        ///< vertices around, not counting the seam vertex
  bool shared;            ///< a take-over's first ring: its parent's tip ring, written by the parent
};

/// Sizes of the bark mesh `build_bark_mesh` writes.
MeshSizes bark_mesh_sizes(const Skeleton& skeleton, const BarkMeshOptions& options = {});
/// Bark as one continuous surface per axis of wood, in the rest pose. Each branch is a tube of
/// rings (one at every segment joint, shared by the two segments, one in the middle of every
/// segment, one at the tip) with smooth normals across its joints and UVs continuous along it.
/// Where a branch begins:
/// - take-over (the thickest child at its parent's tip, leaning < 60 degrees: a sympodial
///   shoot, one arm of a fork): the tube goes on from the parent's tip ring, shared, with
///   the parent's radius, u frame and v, tapering smoothly into its own radius over its first
///   segment: no step, no cap;
/// - fork (other children at the tip): starts at the parent's tip radius too, its base ring
///   sunk into the parent so the crotch has no gap;
/// - side branch: starts on the parent's axis (inside it) and flares into a branch collar.
/// Every vertex is skinned to a segment (see MeshVertex); joint, collar and shared rings blend
/// half to the parent. Writes exactly bark_mesh_sizes() vertices and indices.
void build_bark_mesh(const Skeleton& skeleton, const BarkMeshOptions& options, MeshVertex* vertices,
                     uint32_t* indices);
Mesh build_bark_mesh(const Skeleton& skeleton, const BarkMeshOptions& options = {});
/// The rings build_bark_mesh lays out, branch by branch from base to tip (a take-over's list
/// begins with its parent's tip ring, marked shared).
std::vector<BarkRing> bark_mesh_rings(const Skeleton& skeleton, const BarkMeshOptions& options = {});

/// The one shared leaf model (the paper's textured quad), in the leaf model frame of
/// skeleton.h: one quad, or two crossed quads when `crossed`. segment = 0, weight = 1.
Mesh build_leaf_model(float aspect, bool crossed);

/// All leaves baked into one mesh in the rest pose (for OBJ / glTF), each vertex skinned to
/// its leaf's segment with weight 1. `leaf_of_vertex` (optional) receives the leaf index.
/// Built on up to `threads` threads (0: all hardware threads), the same bits at any count.
Mesh build_leaf_mesh(const Tree& tree, const Mesh& leaf_model, std::vector<uint32_t>* leaf_of_vertex = nullptr,
                     int threads = 0);

}  // namespace treesway
