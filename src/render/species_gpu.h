// What the renderer keeps on the GPU per species (internal header): its looks' textures, its
// mesh levels (full, LOD1, LOD2) and impostor card, and the vertex layouts that read them.
// Every GL name is owned by a gl:: handle, so a species is released by dropping it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/gl_handle.h"
#include "render/texture_upload.h"
#include "treesway/core/math.h"
#include "treesway/render/impostor.h"
#include "treesway/render/renderer.h"
#include "treesway/tree/appearance.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/skeleton.h"

namespace treesway::render {

inline constexpr int kImpostorRows = 8;  // rows of an impostor card, each carried by one trunk matrix

// The GL textures of one species look (several species may share them).
struct LookTextures {
  gl::Texture bark, bark_normal, bark_base, bark_base_normal;  // bark_base*: birch only, else 0
  gl::Texture leaf, leaf_normal;                               // 0 with a user's leaf texture
  Vec3 leaf_mean{1.0f};
};

// The per-instance record of an instanced draw: where the tree's matrices (and flutter) start
// in this frame's buffers, and the dither range it keeps (level cross-fade).
struct InstanceRecord {
  int32_t frame_offset = 0;    // in matrices
  int32_t flutter_offset = -1; // in leaves; -1: no flutter
  float fade_lo = 0.0f, fade_hi = 1.0f;
};

// One mesh level of a species (full, LOD1, LOD2): its bark and which leaves it draws. Its
// vertices address `used` (the segments whose matrices it reads) by position, so a coarse
// level's trees get matrices for those segments only.
struct MeshLevel {
  bool present = false;
  gl::VertexArray bark_vao;
  gl::Buffer bark_vbo, bark_parent_vbo, bark_ebo, bark_sky_vbo;
  GLsizei bark_index_count = 0;
  gl::VertexArray leaf_vao;  // the leaf model of this level
  gl::Buffer leaf_vbo, leaf_ebo;
  GLsizei leaf_index_count = 0;
  gl::Texture leaf_tex;        // its own leaf texture (LOD2 cards), else 0: the look's
  size_t textures = 0;         // index into Renderer::Impl::looks
  Vec3 leaf_scale{1.0f};
  TextureBuffer leaf_data;
  size_t leaf_count = 0;
  std::vector<uint32_t> used;  // skeleton segments, ascending; matrix j of a tree = segment used[j]
  gl::Buffer instance_vbo;
};

// Impostor card and atlas of a species (baked on first use).
struct ImpostorLevel {
  bool baked = false;
  gl::Texture color, normal, depth;
  gl::VertexArray vao;
  gl::Buffer vbo, ebo, instance_vbo;
  GLsizei index_count = 0;
  std::vector<uint32_t> row_segment;  // per card row: the trunk segment that carries it
  std::vector<float> row_z;           // per card row: rest height
  ImpostorAtlas atlas;
};

struct Species {
  Tree tree;
  std::array<MeshLevel, 3> levels;
  ImpostorLevel impostor;
  gl::VertexArray line_vao;
  gl::Buffer line_vbo;
  size_t segment_count = 0, leaf_count = 0;
  std::vector<size_t> trees;  // ids of its trees
  Bounds rest_bounds;
  size_t textures = 0;         // index into Renderer::Impl::looks
  Vec3 leaf_scale{1.0f};       // leaf colour per unit of the per-leaf colour (1 / texture mean)
  float base_height = 0.0f;    // birch: height of the fissured base (m); 0 = none
  CrownLight crown;            // for the sky visibility of coarser levels' vertices
  SpeciesLook look;
  Mesh leaf_model;
};

/// Points attributes 0-4 of the bound VAO at the MeshVertex array in `vbo` (position, normal,
/// uv, segment, weight).
void attrib_mesh_vertex(GLuint vbo);

/// Points the per-instance attributes (6: frame offset, 7: flutter offset, 9: fade range) of
/// the bound VAO at record `first` of `vbo` (InstanceRecord); each advances every `divisor`
/// instances.
void attrib_instance(GLuint vbo, GLuint divisor, size_t first = 0);

}  // namespace treesway::render
