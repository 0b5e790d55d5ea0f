// Skinning on the CPU (internal header, no GL): a pose's per-segment skinning matrices in the
// layout the renderer uploads (three rows of each 3x4 affine matrix, its matrix texture
// buffer), and the skinned positions and normals of mesh vertices, computed exactly as the
// renderer's bark vertex shader does (src/render/shaders.h, kBarkVertex): a linear blend of
// the vertex's segment matrix (weight) and its parent's (1 - weight). Tested without a GL
// context in tests/skinning_test.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "treesway/core/math.h"
#include "treesway/sim/pose.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/skeleton.h"

namespace treesway {

/// Appends instance * segment_skin_matrix(rest, *pose, i) as the three rows of its 3x4 affine
/// part (row r: the matrix's r-th row). `pose` null: the rest pose (the instance matrix alone).
void append_skin_rows(std::vector<Vec4>& out, const Mat4& instance, const Skeleton& rest, const Pose* pose, size_t i);

/// The matrix of three rows appended by append_skin_rows (bottom row 0 0 0 1).
Mat4 skin_rows_matrix(const Vec4* rows);

struct SkinnedVertex {
  Vec3 position;  ///< posed, in the frame `instance` maps to
  Vec3 normal;    ///< unit
};

/// Skins `vertices` (rest pose, the tree frame of `rest`) by `pose` and then `instance`: per
/// vertex M = weight * S(segment) + (1 - weight) * S(parent of segment) (S(segment) again at
/// the root), position M p, normal normalize(mat3(M) n), where S are the matrices of
/// append_skin_rows.
std::vector<SkinnedVertex> skin_vertices(const Skeleton& rest, const Pose& pose, const MeshVertices& vertices,
                                         const Mat4& instance = Mat4(1.0f));

}  // namespace treesway
