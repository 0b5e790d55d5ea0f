// tree_hash: FNV-1a hashes of everything tree generation makes (skeleton, leaves, bark mesh,
// leaf mesh and its leaf-of-vertex map) for every preset and a custom tree, one line each.
// A speed change to generation must leave this output byte for byte the same: build it in
// the tree before and after the change and diff the two outputs (bench/results/tree.md).
//   tree_hash            # every preset at seeds 1 and 7, and the custom tree
#include <cinttypes>
#include <cstdio>
#include <string>
#include <vector>

#include "fnv1a.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

using hashtest::Fnv1a;

static_assert(sizeof(Vec3) == 12 && sizeof(Quat) == 16 && sizeof(MeshVertex) == 40, "hashed as raw bytes");

uint64_t skeleton_hash(const Skeleton& sk) {
  Fnv1a h;
  h.add_sized(sk.parent);
  h.add_sized(sk.branch);
  h.add_sized(sk.base);
  h.add_sized(sk.rotation);
  h.add_sized(sk.length);
  h.add_sized(sk.radius_base);
  h.add_sized(sk.radius_tip);
  for (const Branch& b : sk.branches) {  // field by field: Branch has padding
    h.add(&b.first_segment, sizeof b.first_segment);
    h.add(&b.segment_count, sizeof b.segment_count);
    h.add(&b.parent_segment, sizeof b.parent_segment);
    h.add(&b.parent_branch, sizeof b.parent_branch);
    h.add(&b.attach, sizeof b.attach);
    h.add(&b.level, sizeof b.level);
    h.add(&b.terminal, sizeof b.terminal);
  }
  return h.h;
}

uint64_t leaves_hash(const Leaves& lv) {
  Fnv1a h;
  h.add_sized(lv.segment);
  h.add_sized(lv.position);
  h.add_sized(lv.rotation);
  h.add_sized(lv.size);
  h.add_sized(lv.tint);
  h.add_sized(lv.phase);
  return h.h;
}

uint64_t mesh_hash(const Mesh& m) {
  Fnv1a h;
  h.add_sized(m.vertices);
  h.add_sized(m.indices);
  return h.h;
}

uint64_t vector_hash(const std::vector<uint32_t>& v) {
  Fnv1a h;
  h.add_sized(v);
  return h.h;
}

void report(const std::string& name, const TreeParams& p, uint64_t seed, const BarkMeshOptions& bark) {
  const Tree t = generate_tree(p, seed);
  const Mesh bark_mesh = build_bark_mesh(t.skeleton, bark);
  std::vector<uint32_t> leaf_of_vertex;
  const Mesh leaf_mesh = build_leaf_mesh(t, build_leaf_model(p.leaves.aspect, p.leaves.crossed), &leaf_of_vertex);
  std::printf("%-8s seed %2" PRIu64 "  segments %6zu leaves %7zu  skeleton %016" PRIx64 "  leaves %016" PRIx64
              "  bark %016" PRIx64 " (%zu v)  leaf mesh %016" PRIx64 " (%zu v)  leaf_of_vertex %016" PRIx64 "\n",
              name.c_str(), seed, t.skeleton.size(), t.leaves.count(), skeleton_hash(t.skeleton),
              leaves_hash(t.leaves), mesh_hash(bark_mesh), bark_mesh.vertices.size(), mesh_hash(leaf_mesh),
              leaf_mesh.vertices.size(), vector_hash(leaf_of_vertex));
}

}  // namespace

int main() {
  for (const char* preset : {"oak", "maple", "birch", "willow", "spruce", "pine"})
    for (uint64_t seed : {1u, 7u}) report(preset, load_preset(preset), seed, {});
  // A custom tree that takes the other branches of the generator: a fixed leaf count per
  // terminal branch, crossed cards, hanging short shoots, the pipe model, other bark options.
  TreeParams c = load_preset("birch");
  c.leaves.count = 14;
  c.leaves.crossed = true;
  c.leaves.pipe_ratio = 0.3f;
  c.leaves.twist_variation_deg = 35.0f;
  c.shoots.spacing = 0.2f;
  c.shoots.gravitropism_deg = -25.0f;
  c.shoots.leaves = 3;
  validate(c);
  BarkMeshOptions bark;
  bark.radial_segments = 12;
  bark.collar_rings = 0;
  report("custom", c, 3, bark);
  return 0;
}
