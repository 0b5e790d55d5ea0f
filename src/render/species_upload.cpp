// A species on the GPU (render/species_gpu.h): its looks' textures, mesh levels (bark with
// renumbered segments, instanced leaves and their data), skeleton lines and impostor rows,
// and the vertex layouts the draws read them through.
#include <epoxy/gl.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "render/renderer_impl.h"
#include "render/species_gpu.h"
#include "treesway/core/error.h"
#include "treesway/io/textures.h"

namespace treesway::render {

void attrib_mesh_vertex(GLuint vbo) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  const auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, uv)));
  glEnableVertexAttribArray(3);
  glVertexAttribIPointer(3, 1, GL_UNSIGNED_INT, stride, reinterpret_cast<void*>(offsetof(MeshVertex, segment)));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, weight)));
}

void attrib_instance(GLuint vbo, GLuint divisor, size_t first) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  const auto stride = static_cast<GLsizei>(sizeof(InstanceRecord));
  const size_t base = first * sizeof(InstanceRecord);
  glEnableVertexAttribArray(6);
  glVertexAttribIPointer(6, 1, GL_INT, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, frame_offset)));
  glVertexAttribDivisor(6, divisor);
  glEnableVertexAttribArray(7);
  glVertexAttribIPointer(7, 1, GL_INT, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, flutter_offset)));
  glVertexAttribDivisor(7, divisor);
  glEnableVertexAttribArray(9);
  glVertexAttribPointer(9, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, fade_lo)));
  glVertexAttribDivisor(9, divisor);
}

// The textures of a look, generated (io/textures.h) and uploaded once per distinct look.
size_t Renderer::Impl::look_textures(const SpeciesLook& look) {
  const uint64_t seed = options.texture_seed;
  char key[160];
  std::snprintf(key, sizeof key, "%d %d %.4f %.4f %.4f %.4f", static_cast<int>(look.leaf_shape), static_cast<int>(look.bark),
                static_cast<double>(look.leaf_aspect), static_cast<double>(look.bark_color.x), static_cast<double>(look.bark_color.y),
                static_cast<double>(look.bark_color.z));
  auto it = look_of.find(key);
  if (it != look_of.end()) return it->second;
  LookTextures t;
  const int size = options.texture_size;
  const BarkTextures bark_tx = make_bark_textures(look.bark, look.bark_color, size, seed);
  t.bark = upload_texture(bark_tx.albedo, true);
  t.bark_normal = upload_texture(bark_tx.normal, true);
  if (!bark_tx.base_albedo.empty()) {
    t.bark_base = upload_texture(bark_tx.base_albedo, true);
    t.bark_base_normal = upload_texture(bark_tx.base_normal, true);
  }
  if (!options.leaf_texture) {
    const LeafTextures leaf_tx = make_leaf_textures(look.leaf_shape, std::clamp(look.leaf_aspect, 0.01f, 4.0f), size, seed);
    t.leaf = upload_texture(leaf_tx.albedo, false, true);
    t.leaf_normal = upload_texture(leaf_tx.normal, false);
    t.leaf_mean = leaf_tx.mean;
  }
  looks.push_back(std::move(t));
  look_of.emplace(key, looks.size() - 1);
  return looks.size() - 1;
}

size_t Renderer::add_species(const Tree& tree, const Mesh& bark, const Mesh& leaf_model, const SpeciesLook& look) {
  auto& m = *impl_;
  const auto& sk = tree.skeleton;
  for (const auto& v : bark.vertices)
    TREESWAY_CHECK(v.segment < sk.size(), "bark vertex segment " + std::to_string(v.segment) + " of " + std::to_string(sk.size()));
  for (int32_t s : tree.leaves.segment)
    TREESWAY_CHECK(s >= 0 && static_cast<size_t>(s) < sk.size(), "leaf segment " + std::to_string(s));
  Species sp;
  sp.tree = tree;
  sp.segment_count = sk.size();
  sp.leaf_count = tree.leaves.count();
  sp.textures = m.look_textures(look);
  sp.look = look;
  sp.leaf_model = leaf_model;
  // A user's leaf texture keeps its colours: the per-leaf colours then vary it relatively.
  sp.leaf_scale = m.options.leaf_texture ? 1.0f / glm::max(look.leaf_color, Vec3(0.02f))
                                         : 1.0f / glm::max(m.looks[sp.textures].leaf_mean, Vec3(0.05f));
  // The light inside the crown, from the rest geometry (tree/appearance.h).
  sp.crown = CrownLight(tree, look.leaf_aspect, leaf_card_fill(look.leaf_shape), look.crossed_leaves);
  if (look.bark == BarkPattern::birch) {
    float top = 0.0f;
    for (size_t i = 0; i < sk.size(); ++i) top = std::max(top, sk.tip(i).z);
    sp.base_height = bark_base_height_m(top);
  }

  // Rest bounds: segment ends and leaf stalks, widened by the largest leaf.
  Bounds b{Vec3(1e30f), Vec3(-1e30f)};
  float max_leaf = 0.0f;
  for (size_t i = 0; i < sk.size(); ++i) {
    b.lo = glm::min(b.lo, glm::min(sk.base[i], sk.tip(i)) - Vec3(sk.radius_base[i]));
    b.hi = glm::max(b.hi, glm::max(sk.base[i], sk.tip(i)) + Vec3(sk.radius_base[i]));
  }
  for (float s : tree.leaves.size) max_leaf = std::max(max_leaf, s);
  if (sk.size() == 0) b = Bounds{Vec3(0.0f), Vec3(0.0f)};
  b.lo -= Vec3(max_leaf);
  b.hi += Vec3(max_leaf);
  sp.rest_bounds = b;

  m.upload_level(sp, sp.levels[0], bark, sp.tree, leaf_model, look, nullptr);

  // Skeleton view: one line per segment, base to tip, skinned rigidly by its segment (full level).
  sp.line_vao = gl::VertexArray::generate();
  glBindVertexArray(sp.line_vao.get());
  std::vector<MeshVertex> lines(2 * sk.size());
  for (size_t i = 0; i < sk.size(); ++i) {
    lines[2 * i] = MeshVertex{sk.base[i], kUp, Vec2(0.0f), static_cast<uint32_t>(i), 1.0f};
    lines[2 * i + 1] = MeshVertex{sk.tip(i), kUp, Vec2(0.0f), static_cast<uint32_t>(i), 1.0f};
  }
  sp.line_vbo = gl::Buffer::generate();
  glBindBuffer(GL_ARRAY_BUFFER, sp.line_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(lines.size() * sizeof(MeshVertex)), lines.data(), GL_STATIC_DRAW);
  attrib_mesh_vertex(sp.line_vbo.get());
  attrib_instance(sp.levels[0].instance_vbo.get(), 1);
  glBindVertexArray(0);

  // Impostor rows: the trunk segment at each row's rest height carries that row of the card.
  ImpostorLevel& imp = sp.impostor;
  const Branch trunk = sk.branches.empty() ? Branch{0, static_cast<int32_t>(std::min<size_t>(sk.size(), 1)), -1, -1, 0.0f, 0, false}
                                           : sk.branches[0];
  for (int r = 0; r <= kImpostorRows; ++r) {
    const float z = b.lo.z + (b.hi.z - b.lo.z) * static_cast<float>(r) / static_cast<float>(kImpostorRows);
    uint32_t seg = static_cast<uint32_t>(std::max(trunk.first_segment, 0));
    for (int32_t k = 0; k < trunk.segment_count; ++k) {
      const auto i = static_cast<size_t>(trunk.first_segment + k);
      if (i >= sk.size()) break;
      if (sk.base[i].z <= z) seg = static_cast<uint32_t>(i);
    }
    imp.row_z.push_back(z);
    imp.row_segment.push_back(sk.size() ? seg : 0u);
  }
  check_gl("species upload");
  m.species.push_back(std::move(sp));
  return m.species.size() - 1;
}

// Uploads a mesh level: its bark with segments renumbered into `used` (the segments its
// vertices and their parents read) and its leaves' data.
void Renderer::Impl::upload_level(Species& sp, MeshLevel& lv, const Mesh& bark_mesh, const Tree& tree, const Mesh& leaf_model,
                                  const SpeciesLook& look, const Image* leaf_texture) {
  const Skeleton& sk = sp.tree.skeleton;
  std::vector<uint32_t> leaf_ids(tree.leaves.count());
  for (size_t i = 0; i < leaf_ids.size(); ++i) leaf_ids[i] = static_cast<uint32_t>(i);
  const bool full = &lv == &sp.levels[0];
  // Which segments the level reads: all of them at full detail (so the compact index is the
  // segment itself), else the bark vertices' segments, their parents and the leaves' segments.
  std::vector<int32_t> compact(sk.size(), -1);
  if (full) {
    for (size_t i = 0; i < sk.size(); ++i) compact[i] = 0;
  } else {
    for (const auto& v : bark_mesh.vertices) {
      compact[v.segment] = 0;
      if (sk.parent[v.segment] >= 0) compact[static_cast<size_t>(sk.parent[v.segment])] = 0;
    }
    for (uint32_t l : leaf_ids) compact[static_cast<size_t>(tree.leaves.segment[l])] = 0;
  }
  lv.used.clear();
  for (size_t i = 0; i < sk.size(); ++i)
    if (compact[i] >= 0) {
      compact[i] = static_cast<int32_t>(lv.used.size());
      lv.used.push_back(static_cast<uint32_t>(i));
    }
  lv.present = true;
  lv.instance_vbo = gl::Buffer::generate();

  // Bark: the mesh with renumbered segments, plus each vertex's parent for the two-matrix blend.
  MeshVertices verts = bark_mesh.vertices;
  std::vector<int32_t> parents(verts.size());
  std::vector<float> sky_vis(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const int32_t p = sk.parent[verts[i].segment];
    parents[i] = p < 0 ? -1 : compact[static_cast<size_t>(p)];
    sky_vis[i] = sp.crown.visibility(verts[i].position);
    verts[i].segment = static_cast<uint32_t>(compact[verts[i].segment]);
  }
  lv.bark_vao = gl::VertexArray::generate();
  glBindVertexArray(lv.bark_vao.get());
  lv.bark_vbo = gl::Buffer::generate();
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(MeshVertex)), verts.data(), GL_STATIC_DRAW);
  attrib_mesh_vertex(lv.bark_vbo.get());
  lv.bark_parent_vbo = gl::Buffer::generate();
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_parent_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(parents.size() * sizeof(int32_t)), parents.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(5);
  glVertexAttribIPointer(5, 1, GL_INT, sizeof(int32_t), nullptr);
  lv.bark_sky_vbo = gl::Buffer::generate();
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_sky_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sky_vis.size() * sizeof(float)), sky_vis.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(8);
  glVertexAttribPointer(8, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
  attrib_instance(lv.instance_vbo.get(), 1);
  lv.bark_ebo = gl::Buffer::generate();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, lv.bark_ebo.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(bark_mesh.indices.size() * sizeof(uint32_t)), bark_mesh.indices.data(),
               GL_STATIC_DRAW);
  lv.bark_index_count = static_cast<GLsizei>(bark_mesh.indices.size());

  // Leaves: one model, instanced over (tree, leaf); the tree attributes advance every
  // leaf_count instances (the divisor), the leaf index is gl_InstanceID % leaf_count.
  lv.leaf_count = leaf_ids.size();
  lv.textures = full ? sp.textures : look_textures(look);
  if (leaf_texture) {
    lv.leaf_tex = upload_texture(*leaf_texture, false, true);
    lv.leaf_scale = 1.0f / glm::max(look.leaf_color, Vec3(0.02f));
  } else {
    lv.leaf_scale = full ? sp.leaf_scale
                         : options.leaf_texture ? 1.0f / glm::max(look.leaf_color, Vec3(0.02f))
                                                : 1.0f / glm::max(looks[lv.textures].leaf_mean, Vec3(0.05f));
  }
  if (lv.leaf_count > 0) {
    lv.leaf_vao = gl::VertexArray::generate();
    glBindVertexArray(lv.leaf_vao.get());
    lv.leaf_vbo = gl::Buffer::generate();
    glBindBuffer(GL_ARRAY_BUFFER, lv.leaf_vbo.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.vertices.size() * sizeof(MeshVertex)),
                 leaf_model.vertices.data(), GL_STATIC_DRAW);
    attrib_mesh_vertex(lv.leaf_vbo.get());
    attrib_instance(lv.instance_vbo.get(), static_cast<GLuint>(lv.leaf_count));
    lv.leaf_ebo = gl::Buffer::generate();
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, lv.leaf_ebo.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.indices.size() * sizeof(uint32_t)),
                 leaf_model.indices.data(), GL_STATIC_DRAW);
    lv.leaf_index_count = static_cast<GLsizei>(leaf_model.indices.size());
    // Rest frame of each leaf in the tree's frame: T(rest base) R(rest rot) T(position) R(rotation).
    // A coarser level's leaves get the light of their own crown (lod_look's aspect keeps its
    // leaf area density that of the full crown).
    const CrownLight crown = full ? CrownLight{} : CrownLight(tree, look.leaf_aspect, leaf_card_fill(look.leaf_shape), look.crossed_leaves);
    const CrownLight& cl = full ? sp.crown : crown;
    const std::vector<float> leaf_sky = cl.leaf_visibility(tree, look.leaf_aspect);
    const std::vector<Vec3> leaf_color = leaf_colors(tree, leaf_sky, look.leaf_color, look.leaf_shape, look.season);
    std::vector<Vec4> data(lv.leaf_count * 5);
    for (size_t j = 0; j < lv.leaf_count; ++j) {
      const size_t i = leaf_ids[j];
      const auto s = static_cast<size_t>(tree.leaves.segment[i]);
      const Mat4 rest = glm::translate(Mat4(1.0f), sk.base[s]) * glm::mat4_cast(sk.rotation[s]) *
                        glm::translate(Mat4(1.0f), tree.leaves.position[i]) * glm::mat4_cast(tree.leaves.rotation[i]);
      const Mat4 t = glm::transpose(rest);
      data[5 * j] = t[0];
      data[5 * j + 1] = t[1];
      data[5 * j + 2] = t[2];
      data[5 * j + 3] = Vec4(tree.leaves.size[i], leaf_sky[i], static_cast<float>(compact[s]), tree.leaves.phase[i]);
      data[5 * j + 4] = Vec4(leaf_color[i], 0.0f);
    }
    lv.leaf_data.create();
    lv.leaf_data.upload(data);
  }
  glBindVertexArray(0);
}

void Renderer::set_species_level(size_t species, DetailLevel level, const Mesh& bark, const Leaves& leaves, const Mesh& leaf_model,
                                 const SpeciesLook& look, const Image* leaf_texture) {
  auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  if (level != DetailLevel::lod1 && level != DetailLevel::lod2)
    throw InputError(std::string("set_species_level: level ") + detail_level_name(level) + "; allowed: lod1, lod2");
  if (leaf_texture && leaf_texture->channels != 4) throw InputError("set_species_level: the leaf texture must be RGBA");
  Species& sp = m.species[species];
  for (const auto& v : bark.vertices)
    TREESWAY_CHECK(v.segment < sp.segment_count,
                   "LOD bark vertex segment " + std::to_string(v.segment) + " of " + std::to_string(sp.segment_count));
  for (int32_t s : leaves.segment)
    TREESWAY_CHECK(s >= 0 && static_cast<size_t>(s) < sp.segment_count, "LOD leaf segment " + std::to_string(s));
  Tree t;
  t.skeleton = sp.tree.skeleton;
  t.leaves = leaves;
  t.seed = sp.tree.seed;
  MeshLevel& lv = sp.levels[static_cast<size_t>(level)];
  lv = MeshLevel{};  // drops the level it replaces
  m.upload_level(sp, lv, bark, t, leaf_model, look, leaf_texture);
  check_gl("species level upload");
}

bool Renderer::has_level(size_t species, DetailLevel level) const {
  const auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  if (level == DetailLevel::impostor) return true;
  return m.species[species].levels[static_cast<size_t>(level)].present;
}

}  // namespace treesway::render
