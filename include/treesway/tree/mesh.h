// Meshes built once in the rest pose. Every vertex knows its segment, so animation is only
// new segment frames per step (GPU skinning in the renderer, a glTF skin in the exporter).
// Builders report sizes first and then fill memory the caller owns (meshoptimizer's
// *Bound() + destination habit), so one routine fills a GPU buffer or a glTF buffer.
#pragma once

#include <cstdint>
#include <vector>

#include "treesway/core/math.h"
#include "treesway/tree/skeleton.h"

namespace treesway {

/// A bark vertex, 40 bytes. Skinned by two segments: `segment` with `weight` and its parent
/// segment (skeleton.parent[segment]) with 1 - weight; weight is 1 where there is no parent.
struct MeshVertex {
  Vec3 position;     ///< rest pose, tree frame (m)
  Vec3 normal;       ///< unit
  Vec2 uv;           ///< u around the tube (0..1), v along it in metres / bark texture scale
  uint32_t segment;  ///< index into the skeleton
  float weight;      ///< weight of `segment`; the rest goes to its parent
};
static_assert(sizeof(MeshVertex) == 40, "MeshVertex is uploaded to the GPU as is");

struct Mesh {
  std::vector<MeshVertex> vertices;
  std::vector<uint32_t> indices;  ///< triangles, counter-clockwise seen from outside
  size_t triangle_count() const { return indices.size() / 3; }
};

struct BarkMeshOptions {
  int radial_segments = 8;        ///< vertices around a ring at the trunk (fewer on thin twigs)
  int min_radial_segments = 3;    ///< on the thinnest branches
  float uv_scale_m = 1.0f;        ///< metres of bark per texture repeat along the branch
};

struct MeshSizes {
  size_t vertices = 0;
  size_t indices = 0;
};

/// Sizes of the bark mesh `build_bark_mesh` writes.
MeshSizes bark_mesh_sizes(const Skeleton& skeleton, const BarkMeshOptions& options = {});
/// Continuous tubes along each branch, children starting inside their parent. Writes exactly
/// bark_mesh_sizes() vertices and indices.
void build_bark_mesh(const Skeleton& skeleton, const BarkMeshOptions& options, MeshVertex* vertices,
                     uint32_t* indices);
Mesh build_bark_mesh(const Skeleton& skeleton, const BarkMeshOptions& options = {});

/// The one shared leaf model (the paper's textured quad), in the leaf model frame of
/// skeleton.h: one quad, or two crossed quads when `crossed`. segment = 0, weight = 1.
Mesh build_leaf_model(float aspect, bool crossed);

/// All leaves baked into one mesh in the rest pose (for OBJ / glTF), each vertex skinned to
/// its leaf's segment with weight 1. `leaf_of_vertex` (optional) receives the leaf index.
Mesh build_leaf_mesh(const Tree& tree, const Mesh& leaf_model, std::vector<uint32_t>* leaf_of_vertex = nullptr);

}  // namespace treesway
