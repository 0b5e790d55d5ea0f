// glTF 2.0 writer for swaying trees (docs/gltf.md). Specification: Khronos, "glTF 2.0",
// https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html (skins 3.7.3, animations 3.11,
// binary container 4). Serialisation by tinygltf (Debian libtinygltf-dev); the layout of the
// buffer, the joint hierarchy and the animation are ours.
//
// Skinning as glTF defines it: a vertex v (in the skinned mesh's space) is drawn at
//   sum_k w_k * G(joint_k) * IBM(joint_k) * v
// with G the joint node's global transform. Our mesh data are the rest pose in the tree's
// frame (converted to +y up), the skinned mesh node is a scene root without a transform (the
// validator warns otherwise: a skinned mesh ignores its node's transform), and the joints
// hang below a per-tree node carrying the tree's placement. With IBM = inverse(rest global of
// the joint in the tree frame) the rest pose reproduces the mesh exactly.
#define TINYGLTF_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <queue>
#include <sstream>
#include <tuple>

#include "io/gltf_joints.h"
#include "treesway/core/atomic_file.h"
#include "treesway/core/error.h"
#include "treesway/io/gltf_export.h"
#include "treesway/io/textures.h"
#include "treesway/tree/appearance.h"

namespace treesway {

const char* to_string(LeafFlutterBake mode) {
  switch (mode) {
    case LeafFlutterBake::None: return "none";
    case LeafFlutterBake::Cluster: return "cluster";
    case LeafFlutterBake::PerLeaf: return "leaf";
  }
  return "none";
}

LeafFlutterBake parse_leaf_flutter(const std::string& text) {
  if (text == "none") return LeafFlutterBake::None;
  if (text == "cluster") return LeafFlutterBake::Cluster;
  if (text == "leaf") return LeafFlutterBake::PerLeaf;
  throw InputError(SourceLocation{"", 0, "--leaf-flutter"},
                   "unknown leaf flutter mode '" + text + "' (allowed: none, cluster, leaf)");
}

void validate(const GltfExportOptions& o) {
  require_range(o.duration_s, 1e-3, o.limits.max_duration_s, "clip duration", {"", 0, "--duration"}, "s");
  require_range(o.fps, 1e-3, 1000.0, "sample rate", {"", 0, "--fps"}, "samples/s");
  if (!(o.warmup_s < 0.0)) require_range(o.warmup_s, 0.0, o.limits.max_duration_s, "warm-up", {"", 0, "--warmup"}, "s");
  require_range(o.max_step_s, 1e-5, 0.1, "largest simulation step", {"", 0, "--max-step"}, "s");
  require_range(o.threads, 0, 1024, "threads", {"", 0, "--threads"});
  const double samples = std::ceil(o.duration_s * o.fps - 1e-9) + 1.0;
  if (samples > static_cast<double>(o.limits.max_frames))
    throw InputError(SourceLocation{"", 0, "--fps"},
                     "the clip would hold " + std::to_string(static_cast<long long>(samples)) +
                         " samples (duration x fps + 1); allowed at most --max-frames " +
                         std::to_string(o.limits.max_frames));
}

size_t gltf_sample_count(const GltfExportOptions& o) {
  const double intervals = std::max(1.0, std::ceil(o.duration_s * o.fps - 1e-9));
  return static_cast<size_t>(intervals) + 1;
}

namespace {

// treesway (+z up) -> glTF (+y up): (x, y, z) -> (x, z, -y), a rotation of -90 deg about +x.
Vec3 to_gltf(Vec3 p) { return Vec3(p.x, p.z, -p.y); }
const Quat kToGltf = glm::angleAxis(-0.5f * kPiF, Vec3(1.0f, 0.0f, 0.0f));

// A rigid transform x -> q * x + t, in double: joint locals are differences of world
// transforms (inverse(parent) * child), and in float their noise (~1e-5 m on a 25 m tree)
// would look like motion and cost a translation channel per joint.
using DVec3 = glm::dvec3;
using DQuat = glm::dquat;
struct Rigid {
  DVec3 t{0.0};
  DQuat q{1.0, 0.0, 0.0, 0.0};
  Rigid() = default;
  Rigid(DVec3 t_, DQuat q_) : t(t_), q(q_) {}
  Rigid(Vec3 t_, Quat q_) : t(t_), q(q_) {}
};
Rigid operator*(const Rigid& a, const Rigid& b) { return {a.t + a.q * b.t, glm::normalize(a.q * b.q)}; }
Rigid inverse(const Rigid& a) {
  const DQuat qi = glm::conjugate(a.q);
  return {-(qi * a.t), qi};
}
DVec3 to_gltf(DVec3 p) { return DVec3(p.x, p.z, -p.y); }
const DQuat kToGltfD(kToGltf);
// A root joint's transform relative to its tree node (the tree frame, +y up).
Rigid to_gltf(const Rigid& g) { return {to_gltf(g.t), glm::normalize(kToGltfD * g.q)}; }

// Joint node names: tree<i>_seg<s>, tree<i>_leaves<s>, tree<i>_leaf<l>, the number written
// with at least 6 digits and always a leading zero. Importers rewrite names: Godot 3's glTF
// importer removes zeros before a digit anywhere in a bone name (regex "0+(\d+)" -> "$1"), so a
// plain "seg102" became "seg12" and collided with the real "seg12"; with a leading zero the
// whole digit run is one match and keeps its value ("seg000102" -> "seg102"), so the names
// stay distinct.
std::string joint_node_name(size_t tree, const GltfJointPlan::Joint& j) {
  const char* kind = j.kind == GltfJointPlan::Segments ? "seg" : (j.kind == GltfJointPlan::Leaf ? "leaf" : "leaves");
  std::string number = std::to_string(j.kind == GltfJointPlan::Leaf ? j.leaf : j.segment);
  number.insert(0, std::max<size_t>(6, number.size() + 1) - number.size(), '0');
  return "tree" + std::to_string(tree) + "_" + kind + number;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Joint planning

GltfJointPlan plan_gltf_joints(const Tree& tree, size_t max_joints, LeafFlutterBake flutter) {
  const Skeleton& sk = tree.skeleton;
  const size_t n = sk.size();
  TREESWAY_CHECK(n > 0, "a tree without segments");
  TREESWAY_CHECK(!sk.branches.empty(), "a skeleton without branches");
  const size_t budget = max_joints == 0 ? SIZE_MAX : max_joints;
  GltfJointPlan plan;
  plan.joint_of_segment.assign(n, -1);

  const size_t nb = sk.branches.size();
  // Joints per branch. Uncapped: one per segment. Capped: the first `chosen` branches in
  // breadth-first order get at least one (a prefix of BFS order contains every chosen
  // branch's parent, so the hierarchy stays connected: trunk first, then lower orders);
  // the rest of the budget goes greedily to the branch with the most segments per joint.
  std::vector<int32_t> groups(nb, 0);
  if (budget >= n) {
    for (size_t b = 0; b < nb; ++b) groups[b] = sk.branches[b].segment_count;
  } else {
    const size_t chosen = std::min(nb, budget);
    size_t extra = budget - chosen;
    using Item = std::pair<double, size_t>;  // (segments per joint, branch)
    std::priority_queue<Item> queue;
    for (size_t b = 0; b < chosen; ++b) {
      groups[b] = 1;
      if (sk.branches[b].segment_count > 1) queue.push({static_cast<double>(sk.branches[b].segment_count), b});
    }
    while (extra > 0 && !queue.empty()) {
      const size_t b = queue.top().second;
      queue.pop();
      ++groups[b];
      --extra;
      if (groups[b] < sk.branches[b].segment_count)
        queue.push({static_cast<double>(sk.branches[b].segment_count) / groups[b], b});
    }
  }

  for (size_t b = 0; b < nb; ++b) {
    const Branch& br = sk.branches[b];
    TREESWAY_CHECK(br.first_segment >= 0 && br.segment_count > 0 &&
                       static_cast<size_t>(br.first_segment + br.segment_count) <= n,
                   "branch " + std::to_string(b) + " has a bad segment range");
    const int32_t parent_joint = br.parent_segment < 0 ? -1 : plan.joint_of_segment[static_cast<size_t>(br.parent_segment)];
    TREESWAY_CHECK(br.parent_segment < 0 || parent_joint >= 0,
                   "branch " + std::to_string(b) + " grows from a segment not yet assigned a joint (not BFS order)");
    if (groups[b] == 0) {  // rides rigidly on the joint of the segment it grows from
      for (int32_t s = 0; s < br.segment_count; ++s) plan.joint_of_segment[static_cast<size_t>(br.first_segment + s)] = parent_joint;
      continue;
    }
    // Split the branch into groups[b] contiguous runs of near-equal length, base to tip.
    int32_t prev = parent_joint;
    for (int32_t g = 0; g < groups[b]; ++g) {
      const int32_t lo = static_cast<int32_t>(static_cast<int64_t>(br.segment_count) * g / groups[b]);
      const int32_t hi = static_cast<int32_t>(static_cast<int64_t>(br.segment_count) * (g + 1) / groups[b]);
      GltfJointPlan::Joint j;
      j.kind = GltfJointPlan::Segments;
      j.parent = prev;
      j.segment = br.first_segment + lo;
      j.count = hi - lo;
      const auto id = static_cast<int32_t>(plan.joints.size());
      plan.joints.push_back(j);
      for (int32_t s = lo; s < hi; ++s) plan.joint_of_segment[static_cast<size_t>(br.first_segment + s)] = id;
      prev = id;
    }
  }
  TREESWAY_CHECK(plan.joints.size() <= budget, "joint plan exceeds the cap");
  TREESWAY_CHECK(plan.joints.front().parent == -1, "the first joint must be the trunk's root");

  // Leaf joints from what is left of the budget; degrade leaf -> cluster -> none.
  const Leaves& lv = tree.leaves;
  const size_t nl = lv.count();
  const size_t left = budget == SIZE_MAX ? SIZE_MAX : budget - plan.joints.size();
  plan.joint_of_leaf.resize(nl);
  for (size_t l = 0; l < nl; ++l) plan.joint_of_leaf[l] = plan.joint_of_segment[static_cast<size_t>(lv.segment[l])];
  if (nl == 0) flutter = LeafFlutterBake::None;
  if (flutter == LeafFlutterBake::PerLeaf && left < nl) flutter = LeafFlutterBake::Cluster;
  if (flutter == LeafFlutterBake::Cluster) {
    std::vector<int32_t> carriers(plan.joint_of_leaf);
    std::sort(carriers.begin(), carriers.end());
    const size_t clusters = static_cast<size_t>(std::unique(carriers.begin(), carriers.end()) - carriers.begin());
    if (left < clusters) flutter = LeafFlutterBake::None;
  }
  plan.flutter = flutter;
  if (flutter == LeafFlutterBake::PerLeaf) {
    for (size_t l = 0; l < nl; ++l) {
      GltfJointPlan::Joint j;
      j.kind = GltfJointPlan::Leaf;
      j.parent = plan.joint_of_leaf[l];
      j.segment = lv.segment[l];
      j.leaf = static_cast<int32_t>(l);
      plan.joint_of_leaf[l] = static_cast<int32_t>(plan.joints.size());
      plan.joints.push_back(j);
    }
  } else if (flutter == LeafFlutterBake::Cluster) {
    // Leaves grouped by the joint that carries them, in joint order (deterministic).
    std::vector<std::vector<int32_t>> members(plan.joints.size());
    for (size_t l = 0; l < nl; ++l) members[static_cast<size_t>(plan.joint_of_leaf[l])].push_back(static_cast<int32_t>(l));
    const size_t segment_joints = plan.joints.size();
    for (size_t p = 0; p < segment_joints; ++p) {
      if (members[p].empty()) continue;
      GltfJointPlan::Joint j;
      j.kind = GltfJointPlan::LeafCluster;
      j.parent = static_cast<int32_t>(p);
      j.segment = plan.joints[p].segment;
      j.count = static_cast<int32_t>(members[p].size());
      j.leaf = static_cast<int32_t>(plan.cluster_leaves.size());
      const auto id = static_cast<int32_t>(plan.joints.size());
      for (int32_t l : members[p]) {
        plan.cluster_leaves.push_back(l);
        plan.joint_of_leaf[static_cast<size_t>(l)] = id;
      }
      plan.joints.push_back(j);
    }
  }
  TREESWAY_CHECK(plan.joints.size() <= budget, "leaf joints exceed the cap");
  return plan;
}

// ---------------------------------------------------------------------------------------
// The writer

namespace {

struct GltfMeshData {
  std::vector<Vec3> position, normal;
  std::vector<Vec2> uv;
  std::vector<uint16_t> joints;  // 4 per vertex
  std::vector<float> weights;    // 4 per vertex
  std::vector<uint32_t> indices;
  size_t vertex_count() const { return position.size(); }
};

struct SharedMesh {
  GltfMeshData bark, leaves;
  size_t joint_count = 0;
  int gltf_mesh = -1;
  // With lod: levels 1 and 2 (index 0 and 1), skinned by the same joints.
  bool lod = false;
  GltfMeshData lod_bark[2], lod_leaves[2];
  Leaves lod_leaf_set[2];        // the leaves (or cards) of each level, for their colours
  float card_aspect = 1.0f;
  Image card_texture;            // level 2's cards (empty for a leafless tree)
  Image impostor;                // the impostor atlas hook's image, if any
  int gltf_lod_mesh[2] = {-1, -1};
  float switch_distance_m[2] = {0.0f, 0.0f};
};

struct TreeEntry {
  GltfTreeInput input;
  GltfJointPlan plan;
  size_t mesh = 0;             // index into Impl::meshes
  size_t first_joint = 0;      // offset into the sample arrays
  std::vector<Rigid> rest;     // per joint: rest global in the tree frame (+z up)
  std::vector<Rigid> offset;   // per LeafCluster joint: rest transform relative to its parent
  std::vector<Quat> member_frame;  // per cluster_leaves entry: the leaf's rest rotation in its cluster's parent frame
};

void append_vertex(GltfMeshData& m, const MeshVertex& v, uint16_t j0, float w0, uint16_t j1, float w1) {
  m.position.push_back(to_gltf(v.position));
  Vec3 nrm = to_gltf(v.normal);
  const float len = glm::length(nrm);
  m.normal.push_back(std::isfinite(len) && len > 1e-12f ? nrm / len : Vec3(0.0f, 1.0f, 0.0f));
  m.uv.push_back(v.uv);
  if (j0 == j1) {
    w0 = 1.0f;
    w1 = 0.0f;
    j1 = 0;
  }
  if (w1 <= 0.0f) {
    w0 = 1.0f;
    w1 = 0.0f;
    j1 = 0;
  } else if (w0 <= 0.0f) {
    j0 = j1;
    w0 = 1.0f;
    w1 = 0.0f;
    j1 = 0;
  }
  // glTF: unused influences have weight 0 and (by convention) joint 0.
  const uint16_t js[4] = {j0, j1, 0, 0};
  const float ws[4] = {w0, w1, 0.0f, 0.0f};
  m.joints.insert(m.joints.end(), js, js + 4);
  m.weights.insert(m.weights.end(), ws, ws + 4);
}

// The flutter of a leaf expressed as a rotation about its stalk in the frame `frame` sees it
// in: F' = R F R^-1 with R the leaf's rest rotation in that frame.
Quat conjugated(const Quat& r, const Quat& f) { return glm::normalize(r * f * glm::conjugate(r)); }

class BufferBuilder {
 public:
  tinygltf::Model* model = nullptr;
  std::vector<unsigned char>& data() { return model->buffers[0].data; }

  int view(const void* bytes, size_t size, int target = 0) {
    auto& d = data();
    while (d.size() % 4 != 0) d.push_back(0);  // every view starts 4-byte aligned
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = d.size();
    v.byteLength = size;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    d.insert(d.end(), p, p + size);
    model->bufferViews.push_back(v);
    return static_cast<int>(model->bufferViews.size() - 1);
  }
  int accessor(int view_index, size_t offset, size_t count, int component, int type, bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.byteOffset = offset;
    a.count = count;
    a.componentType = component;
    a.type = type;
    a.normalized = normalized;
    model->accessors.push_back(a);
    return static_cast<int>(model->accessors.size() - 1);
  }
};

template <class V>
void set_bounds(tinygltf::Accessor& a, const V* values, size_t count, int components) {
  std::vector<double> lo(static_cast<size_t>(components), 0.0), hi(static_cast<size_t>(components), 0.0);
  for (size_t i = 0; i < count; ++i) {
    const float* f = reinterpret_cast<const float*>(&values[i]);
    for (int c = 0; c < components; ++c) {
      const double x = f[c];
      if (i == 0 || x < lo[c]) lo[static_cast<size_t>(c)] = x;
      if (i == 0 || x > hi[c]) hi[static_cast<size_t>(c)] = x;
    }
  }
  a.minValues = lo;
  a.maxValues = hi;
}

tinygltf::Value to_value(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      tinygltf::Value::Object o;
      for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = to_value(it.value());
      return tinygltf::Value(std::move(o));
    }
    case nlohmann::json::value_t::array: {
      tinygltf::Value::Array a;
      for (const auto& e : j) a.push_back(to_value(e));
      return tinygltf::Value(std::move(a));
    }
    case nlohmann::json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: {
      const double d = j.get<double>();
      if (std::abs(d) < 2147483647.0) return tinygltf::Value(static_cast<int>(j.get<int64_t>()));
      return tinygltf::Value(d);  // seeds above 2^31: a JSON number (exact to 2^53)
    }
    case nlohmann::json::value_t::number_float: return tinygltf::Value(j.get<double>());
    case nlohmann::json::value_t::string: return tinygltf::Value(j.get<std::string>());
    default: return tinygltf::Value();
  }
}

// ---- Materials (docs/gltf.md "Materials"): per species look, textures from io/textures.h ----

// The textures of one species look, embedded once and shared by every tree that has it.
struct SpeciesMaterials {
  int bark = -1, leaf = -1;
  Vec3 leaf_mean{0.8f};  // mean of the leaf albedo texture (the leaf colours divide by it)
};

int embed_texture(tinygltf::Model& model, BufferBuilder& bb, const Image& image, bool normal_map, const std::string& name) {
  const std::string png = encode_png(gltf_texture_image(image, normal_map));
  tinygltf::Image img;
  img.name = name;
  img.mimeType = "image/png";
  img.bufferView = bb.view(png.data(), png.size());
  model.images.push_back(img);
  tinygltf::Texture tex;
  tex.sampler = 0;
  tex.source = static_cast<int>(model.images.size() - 1);
  model.textures.push_back(tex);
  return static_cast<int>(model.textures.size() - 1);
}

SpeciesMaterials add_species_materials(tinygltf::Model& model, BufferBuilder& bb, const GltfTreeInput& in, const std::string& species) {
  SpeciesMaterials out;
  const BarkTextures bt = make_bark_textures(in.bark, glm::clamp(in.bark_color, Vec3(0.0f), Vec3(1.0f)), 512, 1);
  tinygltf::Material bark;
  bark.name = "bark " + species;
  bark.pbrMetallicRoughness.baseColorTexture.index = embed_texture(model, bb, bt.albedo, false, "bark " + species);
  bark.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  const int orm = embed_texture(model, bb, bt.orm, false, "bark occlusion-roughness " + species);
  bark.pbrMetallicRoughness.metallicRoughnessTexture.index = orm;
  bark.pbrMetallicRoughness.metallicFactor = 1.0;  // times the texture's B = 0
  bark.pbrMetallicRoughness.roughnessFactor = 1.0;
  bark.occlusionTexture.index = orm;
  bark.occlusionTexture.strength = 1.0;
  bark.normalTexture.index = embed_texture(model, bb, bt.normal, true, "bark normal " + species);
  out.bark = static_cast<int>(model.materials.size());
  model.materials.push_back(bark);

  const LeafTextures lt = make_leaf_textures(in.leaf_shape, std::clamp(in.leaf_aspect, 0.01f, 4.0f), 512, 1);
  out.leaf_mean = glm::max(lt.mean, Vec3(0.05f));
  tinygltf::Material leaf;
  leaf.name = "leaf " + species;
  leaf.pbrMetallicRoughness.baseColorTexture.index = embed_texture(model, bb, lt.albedo, false, "leaf " + species);
  // The leaf's colour is its vertices' COLOR_0 (sun and shade leaves, autumn, crown shading).
  leaf.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  leaf.pbrMetallicRoughness.metallicFactor = 0.0;
  leaf.pbrMetallicRoughness.roughnessFactor = 0.55;  // a waxy cuticle: a soft highlight
  leaf.normalTexture.index = embed_texture(model, bb, lt.normal, true, "leaf normal " + species);
  leaf.alphaMode = "MASK";
  // 0.2, not the usual 0.5: clients build their own mipmaps by averaging, so a leaf a few
  // pixels wide samples a level whose alpha is about the outline's share of the card (0.2 to
  // 0.55, leaf_card_fill) and vanished at 0.5. Three.js in Chromium: the oak's crown fill
  // 0.48 at 0.5, 0.80 at 0.2 (ez-tree's Oak Large: 0.80); close up the outline grows by a
  // fraction of a texel.
  leaf.alphaCutoff = 0.2;
  leaf.doubleSided = true;
  // Light through the blade (KHR_materials_diffuse_transmission): a thin leaf passes about
  // 40 % of the light diffusely, tinted by chlorophyll; clients without it ignore it.
  tinygltf::Value::Object dt;
  dt["diffuseTransmissionFactor"] = tinygltf::Value(0.4);
  const Vec3 tc = glm::clamp(in.leaf_color / std::max(in.leaf_color.y, 0.05f) * Vec3(0.85f, 1.0f, 0.6f), Vec3(0.0f), Vec3(1.0f));
  dt["diffuseTransmissionColorFactor"] =
      tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(double(tc.x)), tinygltf::Value(double(tc.y)), tinygltf::Value(double(tc.z))});
  leaf.extensions["KHR_materials_diffuse_transmission"] = tinygltf::Value(std::move(dt));
  out.leaf = static_cast<int>(model.materials.size());
  model.materials.push_back(leaf);
  return out;
}

// COLOR_0 of a tree's bark and leaves: the crown's sky visibility (CrownLight, computed from
// the rest geometry), so the interior is darker than the rim in any client; for leaves also
// the per-leaf colour (leaf_colors), divided by the texture's mean so that texture x COLOR_0
// is the leaf's colour. All values in [0, 1].
// `leaf_set`: the leaves the leaf mesh holds when they are not the tree's own (a level of
// detail's; the crown's light is still the full tree's).
void crown_colors(const GltfTreeInput& in, const Vec3& leaf_mean, const GltfMeshData& bark, const GltfMeshData& leaves,
                  std::vector<Vec4>& bark_color, std::vector<Vec4>& leaf_color, const Leaves* leaf_set = nullptr) {
  const Tree& full = *in.tree;
  Tree lod_tree;
  if (leaf_set) {
    lod_tree.skeleton = full.skeleton;
    lod_tree.leaves = *leaf_set;
  }
  const Tree& tree = leaf_set ? lod_tree : full;
  const CrownLight light(full, in.leaf_aspect, leaf_card_fill(in.leaf_shape), in.crossed_leaves);
  float top = 0.0f;
  for (size_t i = 0; i < tree.skeleton.size(); ++i) top = std::max(top, tree.skeleton.tip(i).z);
  const float base_h = in.bark == BarkPattern::birch ? bark_base_height_m(top) : 0.0f;
  bark_color.resize(bark.vertex_count());
  for (size_t i = 0; i < bark.vertex_count(); ++i) {
    const Vec3 g = bark.position[i];
    const Vec3 p(g.x, -g.z, g.y);  // back to the tree frame (+z up)
    float c = 0.35f + 0.65f * light.visibility(p);
    // Birch: the dark fissured base (the renderer draws its own texture there).
    if (base_h > 0.0f) c *= glm::mix(0.3f, 1.0f, std::clamp((p.z - 0.4f * base_h) / (0.6f * base_h), 0.0f, 1.0f));
    bark_color[i] = Vec4(c, c, c, 1.0f);
  }
  leaf_color.clear();
  const size_t nl = tree.leaves.count();
  if (nl == 0 || leaves.vertex_count() == 0) return;
  TREESWAY_CHECK(leaves.vertex_count() % nl == 0, "leaf vertices are whole leaves");
  const size_t per_leaf = leaves.vertex_count() / nl;
  const std::vector<float> vis = light.leaf_visibility(tree, in.leaf_aspect);
  const std::vector<Vec3> col = leaf_colors(tree, vis, in.leaf_color, in.leaf_shape, in.season);
  leaf_color.resize(leaves.vertex_count());
  for (size_t i = 0; i < leaves.vertex_count(); ++i) {
    const size_t l = i / per_leaf;
    const Vec3 c = glm::clamp(col[l] / leaf_mean * (0.55f + 0.45f * vis[l]), Vec3(0.0f), Vec3(1.0f));
    leaf_color[i] = Vec4(c, 1.0f);
  }
}

// TANGENT for the normal maps (Lengyel 2001: per-triangle UV gradients summed per vertex,
// orthogonalised against the normal). The bitangent cross(N, T) * w points toward -v, the
// image's top row in glTF, where the normal maps' +y points (they are flipped for glTF by
// gltf_texture_image). Degenerate UV triangles add nothing; a vertex left without a direction
// takes any one perpendicular to its normal.
std::vector<Vec4> vertex_tangents(const GltfMeshData& m) {
  const size_t nv = m.vertex_count();
  std::vector<Vec3> t(nv, Vec3(0.0f)), b(nv, Vec3(0.0f));
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const uint32_t a = m.indices[i], c1 = m.indices[i + 1], c2 = m.indices[i + 2];
    const Vec3 e1 = m.position[c1] - m.position[a], e2 = m.position[c2] - m.position[a];
    const Vec2 d1 = m.uv[c1] - m.uv[a], d2 = m.uv[c2] - m.uv[a];
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::abs(det) > 1e-12f)) continue;
    const Vec3 tu = (e1 * d2.y - e2 * d1.y) / det, tv = (e2 * d1.x - e1 * d2.x) / det;
    for (uint32_t k : {a, c1, c2}) {
      t[k] += tu;
      b[k] += tv;
    }
  }
  std::vector<Vec4> out(nv);
  for (size_t i = 0; i < nv; ++i) {
    const Vec3 n = m.normal[i];
    Vec3 x = t[i] - n * glm::dot(n, t[i]);
    if (!(glm::dot(x, x) > 1e-20f)) x = glm::cross(n, std::abs(n.x) < 0.9f ? Vec3(1.0f, 0.0f, 0.0f) : Vec3(0.0f, 1.0f, 0.0f));
    x = glm::normalize(x);
    out[i] = Vec4(x, glm::dot(glm::cross(n, x), -b[i]) < 0.0f ? -1.0f : 1.0f);
  }
  return out;
}


}  // namespace

struct GltfWriter::Impl {
  GltfExportOptions options;
  size_t samples = 0;
  std::vector<TreeEntry> trees;
  std::vector<SharedMesh> meshes;
  std::map<const Tree*, size_t> mesh_of_tree;
  size_t total_joints = 0;
  // Per joint (over all trees), samples contiguous: local rotation and translation relative
  // to the parent joint (the tree node for a root joint), glTF axes.
  std::vector<Quat> rot;
  std::vector<Vec3> trans;
  std::vector<uint8_t> sampled;
  std::string asset_extras = "{}";

  void global_transforms(const TreeEntry& e, const Pose& pose, std::vector<Rigid>& out) const {
    out.resize(e.plan.joints.size());
    for (size_t j = 0; j < e.plan.joints.size(); ++j) {
      const auto& jt = e.plan.joints[j];
      const auto s = static_cast<size_t>(jt.segment);
      const Rigid seg{pose.base[s], pose.rotation[s]};
      switch (jt.kind) {
        case GltfJointPlan::Segments: out[j] = seg; break;
        case GltfJointPlan::Leaf: {
          // Carried by the joint its segment belongs to, at the rest offset: with a joint cap
          // the segment moves rigidly with its group, and so must the leaf, or it would float
          // off the bark. Without a cap this is exactly leaf_world_matrix.
          const auto l = static_cast<size_t>(jt.leaf);
          const Quat flutter = l < pose.leaf_rotation.size() ? pose.leaf_rotation[l] : Quat(1.0f, 0.0f, 0.0f, 0.0f);
          out[j] = out[static_cast<size_t>(jt.parent)] * e.offset[j] * Rigid{Vec3(0.0f), flutter};
          break;
        }
        case GltfJointPlan::LeafCluster: {
          // Rocks about the members' centroid by their mean flutter (each member's flutter
          // turned into the parent frame first, so the mean is of comparable rotations).
          Vec4 sum(0.0f);
          for (int32_t m = 0; m < jt.count; ++m) {
            const auto idx = static_cast<size_t>(jt.leaf + m);
            const auto l = static_cast<size_t>(e.plan.cluster_leaves[idx]);
            const Quat f = l < pose.leaf_rotation.size() ? pose.leaf_rotation[l] : Quat(1.0f, 0.0f, 0.0f, 0.0f);
            Quat c = conjugated(e.member_frame[idx], f);
            if (c.w < 0.0f) c = -c;  // one hemisphere, so the mean does not cancel
            sum += Vec4(c.x, c.y, c.z, c.w);
          }
          const float len = glm::length(sum);
          const Quat mean = len > 1e-12f ? Quat(sum.w / len, sum.x / len, sum.y / len, sum.z / len) : Quat(1, 0, 0, 0);
          out[j] = out[static_cast<size_t>(jt.parent)] * e.offset[j] * Rigid{Vec3(0.0f), mean};
          break;
        }
      }
    }
  }
};

GltfWriter::GltfWriter(const GltfExportOptions& options) : impl_(std::make_unique<Impl>()) {
  validate(options);
  impl_->options = options;
  impl_->samples = gltf_sample_count(options);
}
GltfWriter::~GltfWriter() = default;

void GltfWriter::set_asset_extras(const std::string& json_object) {
  const auto j = nlohmann::json::parse(json_object, nullptr, false);
  TREESWAY_CHECK(j.is_object(), "asset extras must be a JSON object");
  impl_->asset_extras = json_object;
}

size_t GltfWriter::add_tree(const GltfTreeInput& input) {
  auto& im = *impl_;
  TREESWAY_CHECK(input.tree != nullptr, "add_tree without a tree");
  TREESWAY_CHECK(im.sampled.empty(), "add_tree after the first sample");
  const Tree& tree = *input.tree;
  TreeEntry e;
  e.input = input;
  e.plan = plan_gltf_joints(tree, input.max_joints > 0 ? input.max_joints : im.options.max_joints, im.options.leaf_flutter);
  const size_t nj = e.plan.joints.size();
  if (nj > 65535)
    throw InputError(SourceLocation{"", 0, "--max-joints"},
                     "tree '" + input.name + "' needs " + std::to_string(nj) +
                         " joints; glTF JOINTS_0 holds at most 65535 per skin: pass --max-joints 65535 or fewer");

  // Rest transforms and the cluster offsets (from the rest pose).
  const Pose rest = Pose::rest(tree);
  e.offset.assign(nj, Rigid{});
  e.member_frame.resize(e.plan.cluster_leaves.size());
  {
    const Skeleton& sk = tree.skeleton;
    const Leaves& lv = tree.leaves;
    for (size_t j = 0; j < nj; ++j) {
      const auto& jt = e.plan.joints[j];
      if (jt.kind == GltfJointPlan::Leaf) {
        const auto& pj = e.plan.joints[static_cast<size_t>(jt.parent)];
        const auto ps = static_cast<size_t>(pj.segment), s = static_cast<size_t>(jt.segment), l = static_cast<size_t>(jt.leaf);
        e.offset[j] = inverse(Rigid{sk.base[ps], sk.rotation[ps]}) * Rigid{sk.base[s], sk.rotation[s]} *
                      Rigid{lv.position[l], lv.rotation[l]};
        continue;
      }
      if (jt.kind != GltfJointPlan::LeafCluster) continue;
      const Rigid parent_rest{sk.base[static_cast<size_t>(e.plan.joints[static_cast<size_t>(jt.parent)].segment)],
                              sk.rotation[static_cast<size_t>(e.plan.joints[static_cast<size_t>(jt.parent)].segment)]};
      const Rigid to_parent = inverse(parent_rest);
      DVec3 centroid(0.0);
      for (int32_t m = 0; m < jt.count; ++m) {
        const auto idx = static_cast<size_t>(jt.leaf + m);
        const auto l = static_cast<size_t>(e.plan.cluster_leaves[idx]);
        const auto s = static_cast<size_t>(lv.segment[l]);
        const Rigid leaf_rest = Rigid{sk.base[s], sk.rotation[s]} * Rigid{lv.position[l], lv.rotation[l]};
        const Rigid in_parent = to_parent * leaf_rest;
        centroid += in_parent.t;
        e.member_frame[idx] = Quat(in_parent.q);
      }
      e.offset[j] = Rigid{centroid / static_cast<double>(jt.count), DQuat(1.0, 0.0, 0.0, 0.0)};
    }
  }
  im.global_transforms(e, rest, e.rest);

  // Meshes, shared by trees with the same geometry.
  auto found = im.mesh_of_tree.find(input.tree);
  if (found != im.mesh_of_tree.end()) {
    e.mesh = found->second;
  } else {
    SharedMesh sm;
    sm.joint_count = nj;
    const Mesh bark = build_bark_mesh(tree.skeleton, im.options.bark);
    const auto& parent = tree.skeleton.parent;
    for (const MeshVertex& v : bark.vertices) {
      TREESWAY_CHECK(v.segment < tree.skeleton.size(), "bark vertex with a bad segment");
      const auto j0 = static_cast<uint16_t>(e.plan.joint_of_segment[v.segment]);
      const int32_t p = parent[v.segment];
      const auto j1 = p < 0 ? j0 : static_cast<uint16_t>(e.plan.joint_of_segment[static_cast<size_t>(p)]);
      const float w = std::clamp(std::isfinite(v.weight) ? v.weight : 1.0f, 0.0f, 1.0f);
      append_vertex(sm.bark, v, j0, w, j1, 1.0f - w);
    }
    sm.bark.indices = bark.indices;
    if (tree.leaves.count() > 0) {
      const Mesh model = build_leaf_model(input.leaf_aspect, input.crossed_leaves);
      std::vector<uint32_t> leaf_of_vertex;
      const Mesh leaves = build_leaf_mesh(tree, model, &leaf_of_vertex);
      TREESWAY_CHECK(leaf_of_vertex.size() == leaves.vertices.size(), "leaf mesh without leaf indices");
      for (size_t i = 0; i < leaves.vertices.size(); ++i) {
        const auto j = static_cast<uint16_t>(e.plan.joint_of_leaf[leaf_of_vertex[i]]);
        append_vertex(sm.leaves, leaves.vertices[i], j, 1.0f, j, 0.0f);
      }
      sm.leaves.indices = leaves.indices;
    }
    if (im.options.lod) {
      // Levels 1 and 2 on the same joints: bark vertices as the full ones (their segments'
      // joints), a level-1 leaf on the joint of the leaf it stands for (so it flutters with
      // its cluster), a card rigidly on its segment's joint.
      TreeLods built;
      const TreeLods* lods = input.lods;
      if (!lods) {
        built = build_tree_lods(tree, bark, build_leaf_model(input.leaf_aspect, input.crossed_leaves), im.options.lod_options);
        lods = &built;
      }
      sm.lod = true;
      for (int level = 1; level < kLodLevels; ++level) {
        const LodLevel& L = lods->levels[size_t(level)];
        GltfMeshData& mb = sm.lod_bark[level - 1];
        GltfMeshData& ml = sm.lod_leaves[level - 1];
        for (const MeshVertex& v : L.bark.vertices) {
          TREESWAY_CHECK(v.segment < tree.skeleton.size(), "LOD bark vertex with a bad segment");
          const auto j0 = static_cast<uint16_t>(e.plan.joint_of_segment[v.segment]);
          const int32_t p = parent[v.segment];
          const auto j1 = p < 0 ? j0 : static_cast<uint16_t>(e.plan.joint_of_segment[static_cast<size_t>(p)]);
          const float w = std::clamp(std::isfinite(v.weight) ? v.weight : 1.0f, 0.0f, 1.0f);
          append_vertex(mb, v, j0, w, j1, 1.0f - w);
        }
        mb.indices = L.bark.indices;
        sm.switch_distance_m[level - 1] = L.switch_distance_m;
        if (L.leaves.count() == 0) continue;
        std::vector<uint32_t> leaf_of_vertex;
        Tree lt;
        lt.skeleton = tree.skeleton;
        lt.leaves = L.leaves;
        const Mesh lm = build_leaf_mesh(lt, L.leaf_model, &leaf_of_vertex);
        for (size_t i = 0; i < lm.vertices.size(); ++i) {
          const uint32_t k = leaf_of_vertex[i];
          const auto j = static_cast<uint16_t>(L.cards ? e.plan.joint_of_segment[static_cast<size_t>(L.leaves.segment[k])]
                                                       : e.plan.joint_of_leaf[L.source_leaf[k]]);
          append_vertex(ml, lm.vertices[i], j, 1.0f, j, 0.0f);
        }
        ml.indices = lm.indices;
        sm.lod_leaf_set[level - 1] = L.leaves;
        if (L.cards) sm.card_aspect = L.card_aspect;
      }
      if (lods->levels[2].leaves.count() > 0) {
        if (input.card_texture) {
          sm.card_texture = *input.card_texture;
        } else {
          if (!im.options.bake_cards)
            throw RuntimeError("glTF levels of detail: the card texture of '" + input.name +
                               "' is needed and no baker was given (GltfExportOptions::bake_cards, render::bake_card_texture)");
          sm.card_texture = im.options.bake_cards(tree, *lods, input);
        }
        TREESWAY_CHECK(sm.card_texture.channels == 4 && !sm.card_texture.empty(), "the card texture must be RGBA");
      }
      if (im.options.impostor_atlas) sm.impostor = im.options.impostor_atlas(tree, input);
    }
    for (const auto* m : {&sm.bark, &sm.leaves, &sm.lod_bark[0], &sm.lod_leaves[0], &sm.lod_bark[1], &sm.lod_leaves[1]})
      for (uint32_t idx : m->indices) TREESWAY_CHECK(idx < m->vertex_count(), "mesh index out of range");
    e.mesh = im.meshes.size();
    im.mesh_of_tree[input.tree] = e.mesh;
    im.meshes.push_back(std::move(sm));
  }
  TREESWAY_CHECK(im.meshes[e.mesh].joint_count == nj, "trees sharing a mesh must have the same joint plan");
  e.first_joint = im.total_joints;
  im.total_joints += nj;
  // A GLB stores chunk lengths as uint32 (glTF 2.0 section 4.4), so the binary chunk must stay
  // below 4 GiB; refuse here, before any simulation, rather than after it. Estimate: the
  // meshes, the rotation keys, and translation keys for at most every joint.
  double bytes = static_cast<double>(im.total_joints) * static_cast<double>(im.samples) * (16.0 + 12.0);
  for (const SharedMesh& m : im.meshes)
    for (const GltfMeshData* d : {&m.bark, &m.leaves, &m.lod_bark[0], &m.lod_leaves[0], &m.lod_bark[1], &m.lod_leaves[1]})
      bytes += static_cast<double>(d->vertex_count()) * 56.0 + static_cast<double>(d->indices.size()) * 4.0;
  if (bytes > 4.0e9)
    throw InputError(SourceLocation{"", 0, "--max-joints"},
                     "the file would hold about " + std::to_string(static_cast<long long>(bytes / 1e6)) + " MB (" +
                         std::to_string(im.total_joints) + " joints x " + std::to_string(im.samples) +
                         " samples); a glTF binary holds at most 4 GiB: lower --max-joints, --fps or --duration");
  im.trees.push_back(std::move(e));
  return im.trees.size() - 1;
}

void GltfWriter::add_sample(size_t index, const std::vector<const Pose*>& poses) {
  auto& im = *impl_;
  TREESWAY_CHECK(index < im.samples, "sample index " + std::to_string(index) + " >= " + std::to_string(im.samples));
  TREESWAY_CHECK(poses.size() == im.trees.size(), "one pose per tree");
  if (im.sampled.empty()) {
    im.sampled.assign(im.samples, 0);
    im.rot.assign(im.total_joints * im.samples, Quat(1.0f, 0.0f, 0.0f, 0.0f));
    im.trans.assign(im.total_joints * im.samples, Vec3(0.0f));
  }
  std::vector<Rigid> global;
  for (size_t t = 0; t < im.trees.size(); ++t) {
    const TreeEntry& e = im.trees[t];
    const Pose& pose = *poses[t];
    const Tree& tree = *e.input.tree;
    TREESWAY_CHECK(pose.rotation.size() == tree.skeleton.size() && pose.base.size() == tree.skeleton.size(),
                   "pose of tree " + std::to_string(t) + " does not match its skeleton");
    im.global_transforms(e, pose, global);
    for (size_t j = 0; j < global.size(); ++j) {
      const int32_t p = e.plan.joints[j].parent;
      Rigid local;
      if (p < 0) {  // relative to the tree node, whose frame is the tree's, +y up
        local = to_gltf(global[j]);
      } else {  // relative transforms do not depend on the axis convention
        local = inverse(global[static_cast<size_t>(p)]) * global[j];
      }
      const size_t k = (e.first_joint + j) * im.samples + index;
      // Keep consecutive keys in one hemisphere so LINEAR (slerp) takes the short way.
      Quat q(local.q);
      if (index > 0 && im.sampled[index - 1] && glm::dot(im.rot[k - 1], q) < 0.0f) q = -q;
      im.rot[k] = q;
      im.trans[k] = Vec3(local.t);
    }
  }
  im.sampled[index] = 1;
}

GltfExportStats GltfWriter::write(const std::filesystem::path& path) {
  auto& im = *impl_;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool binary = ext == ".glb";
  if (!binary && ext != ".gltf")
    throw InputError(SourceLocation{"", 0, "-o"}, "output '" + path.string() + "': the name must end in .glb or .gltf");
  TREESWAY_CHECK(!im.trees.empty(), "nothing to write: no trees were added");
  for (size_t k = 0; k < im.samples; ++k)
    TREESWAY_CHECK(!im.sampled.empty() && im.sampled[k], "sample " + std::to_string(k) + " was never recorded");
  const size_t S = im.samples;

  // Seamless loop: spread the mismatch between the last and the first key linearly over the
  // clip (rotation: slerp of the residual; translation: linear), so key S-1 == key 0 exactly
  // and the correction is zero at the start and grows smoothly.
  double loop_residual = 0.0;
  size_t loop_residual_joint = 0;  // over all trees
  if (im.options.loop && S > 1) {
    for (size_t j = 0; j < im.total_joints; ++j) {
      Quat* r = &im.rot[j * S];
      Vec3* t = &im.trans[j * S];
      Quat last = r[S - 1];
      if (glm::dot(last, r[0]) < 0.0f) last = -last;
      const Quat residual = glm::normalize(r[0] * glm::conjugate(last));  // takes last to first
      const double angle = 2.0 * std::acos(std::min(1.0, std::abs(static_cast<double>(residual.w))));
      if (angle > loop_residual) loop_residual = angle, loop_residual_joint = j;
      const Vec3 dt = t[0] - t[S - 1];
      for (size_t k = 1; k + 1 < S; ++k) {
        const float a = static_cast<float>(k) / static_cast<float>(S - 1);
        const Quat c = glm::slerp(Quat(1.0f, 0.0f, 0.0f, 0.0f), residual, a);
        r[k] = glm::normalize(c * r[k]);
        if (glm::dot(r[k], r[k - 1]) < 0.0f) r[k] = -r[k];
        t[k] += dt * a;
      }
      r[S - 1] = r[0];
      t[S - 1] = t[0];
    }
  }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "treesway 0.1.0";
  model.buffers.emplace_back();
  BufferBuilder bb;
  bb.model = &model;

  // One sampler for every texture; the textures come with the materials, per species look.
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = TINYGLTF_TEXTURE_WRAP_REPEAT;
  sampler.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
  model.samplers.push_back(sampler);
  GltfExportStats stats;
  stats.loop_residual_deg = degrees(loop_residual);
  if (loop_residual > 0.0)
    for (size_t ti = 0; ti < im.trees.size(); ++ti) {
      const TreeEntry& e = im.trees[ti];
      if (loop_residual_joint >= e.first_joint && loop_residual_joint < e.first_joint + e.plan.joints.size())
        stats.loop_residual_joint = joint_node_name(ti, e.plan.joints[loop_residual_joint - e.first_joint]);
    }
  stats.samples = S;
  stats.trees = im.trees.size();
  stats.joints = im.total_joints;

  // Meshes: one glTF mesh per distinct tree geometry, bark and leaves as two primitives.
  std::map<std::tuple<std::string, float, float, float, float, float, float, int, int, int, float>, SpeciesMaterials> material_of;
  std::map<size_t, int> card_material_of, impostor_image_of;
  for (size_t mi = 0; mi < im.meshes.size(); ++mi) {
    SharedMesh& sm = im.meshes[mi];
    tinygltf::Mesh mesh;
    mesh.name = "tree_mesh" + std::to_string(mi);
    // Materials of this geometry's species: bark with its normal and occlusion maps; leaves
    // cut out by the texture's alpha (MASK), seen from both sides, letting light through.
    const TreeEntry& owner = *std::find_if(im.trees.begin(), im.trees.end(), [&](const TreeEntry& e) { return e.mesh == mi; });
    const std::string species = owner.input.species.empty() ? std::to_string(mi) : owner.input.species;
    // Trees of one species (different seeds, hence meshes) share its pair of materials.
    const GltfTreeInput& in = owner.input;
    const auto key = std::make_tuple(species, in.bark_color.x, in.bark_color.y, in.bark_color.z, in.leaf_color.x, in.leaf_color.y,
                                     in.leaf_color.z, static_cast<int>(in.leaf_shape), static_cast<int>(in.bark),
                                     static_cast<int>(in.season), in.leaf_aspect);
    auto known = material_of.find(key);
    if (known == material_of.end()) known = material_of.emplace(key, add_species_materials(model, bb, in, species)).first;
    const SpeciesMaterials& mats = known->second;
    std::vector<Vec4> bark_color, leaf_color;
    crown_colors(in, mats.leaf_mean, sm.bark, sm.leaves, bark_color, leaf_color);
    // One primitive: every attribute in its own view (docs/gltf.md "buffer").
    auto add_primitive = [&](tinygltf::Mesh& target, GltfMeshData* m, int mat, const std::vector<Vec4>& color, size_t& tris) {
      if (m->vertex_count() == 0 || m->indices.empty()) return;
      const size_t nv = m->vertex_count();
      tinygltf::Primitive prim;
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      prim.material = mat;
      int a = bb.accessor(bb.view(m->position.data(), nv * sizeof(Vec3), TINYGLTF_TARGET_ARRAY_BUFFER), 0, nv,
                          TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
      set_bounds(model.accessors[static_cast<size_t>(a)], m->position.data(), nv, 3);
      prim.attributes["POSITION"] = a;
      prim.attributes["NORMAL"] = bb.accessor(bb.view(m->normal.data(), nv * sizeof(Vec3), TINYGLTF_TARGET_ARRAY_BUFFER), 0,
                                              nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
      prim.attributes["TEXCOORD_0"] = bb.accessor(bb.view(m->uv.data(), nv * sizeof(Vec2), TINYGLTF_TARGET_ARRAY_BUFFER), 0,
                                                  nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
      const std::vector<Vec4> tangent = vertex_tangents(*m);
      prim.attributes["TANGENT"] = bb.accessor(bb.view(tangent.data(), nv * sizeof(Vec4), TINYGLTF_TARGET_ARRAY_BUFFER), 0, nv,
                                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
      if (color.size() == nv)
        prim.attributes["COLOR_0"] = bb.accessor(bb.view(color.data(), nv * sizeof(Vec4), TINYGLTF_TARGET_ARRAY_BUFFER), 0, nv,
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
      prim.attributes["JOINTS_0"] = bb.accessor(bb.view(m->joints.data(), m->joints.size() * sizeof(uint16_t), TINYGLTF_TARGET_ARRAY_BUFFER),
                                                0, nv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4);
      prim.attributes["WEIGHTS_0"] = bb.accessor(bb.view(m->weights.data(), m->weights.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER),
                                                 0, nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
      if (nv <= 65535) {
        std::vector<uint16_t> small(m->indices.begin(), m->indices.end());
        prim.indices = bb.accessor(bb.view(small.data(), small.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), 0,
                                   small.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR);
      } else {
        prim.indices = bb.accessor(bb.view(m->indices.data(), m->indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), 0,
                                   m->indices.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR);
      }
      if (&tris == &stats.triangles) stats.vertices += nv;  // level 0's, as without LODs
      tris += m->indices.size() / 3;
      target.primitives.push_back(prim);
    };
    for (GltfMeshData* m : {&sm.bark, &sm.leaves})
      add_primitive(mesh, m, m == &sm.bark ? mats.bark : mats.leaf, m == &sm.bark ? bark_color : leaf_color, stats.triangles);
    TREESWAY_CHECK(!mesh.primitives.empty(), "a tree without bark or leaf triangles");
    sm.gltf_mesh = static_cast<int>(model.meshes.size());
    model.meshes.push_back(mesh);
    if (!sm.lod) continue;
    // Levels 1 and 2: the species' bark material; level 1's leaves the leaf material, level
    // 2's cards their own (the baked card texture, alpha-masked like the leaves).
    int card_material = -1;
    if (!sm.card_texture.empty()) {
      tinygltf::Material cards = model.materials[static_cast<size_t>(mats.leaf)];
      cards.name = "leaf cards " + species;
      cards.normalTexture = tinygltf::NormalTextureInfo();
      cards.pbrMetallicRoughness.baseColorTexture.index = embed_texture(model, bb, sm.card_texture, false, "leaf cards " + species);
      card_material = static_cast<int>(model.materials.size());
      model.materials.push_back(cards);
      card_material_of[mi] = card_material;
    }
    for (int level = 0; level < 2; ++level) {
      tinygltf::Mesh lod;
      lod.name = mesh.name + "_LOD" + std::to_string(level + 1);
      const bool cards = level == 1;
      std::vector<Vec4> lb, ll;
      // Cards carry their colour in the texture: COLOR_0 varies it relatively (leaf colour
      // over the species' mean), as the renderer does with a leaf texture of one's own.
      crown_colors(in, cards ? glm::max(in.leaf_color, Vec3(0.02f)) : mats.leaf_mean, sm.lod_bark[level], sm.lod_leaves[level], lb,
                   ll, &sm.lod_leaf_set[level]);
      add_primitive(lod, &sm.lod_bark[level], mats.bark, lb, stats.lod_triangles[level]);
      add_primitive(lod, &sm.lod_leaves[level], cards ? card_material : mats.leaf, ll, stats.lod_triangles[level]);
      TREESWAY_CHECK(!lod.primitives.empty(), "a level of detail without triangles");
      sm.gltf_lod_mesh[level] = static_cast<int>(model.meshes.size());
      model.meshes.push_back(lod);
    }
    if (!sm.impostor.empty()) {
      tinygltf::Image img;
      img.name = "impostor " + species;
      img.mimeType = "image/png";
      const std::string png = encode_png(gltf_texture_image(sm.impostor, false));
      img.bufferView = bb.view(png.data(), png.size());
      impostor_image_of[mi] = static_cast<int>(model.images.size());
      model.images.push_back(img);
    }
  }
  if (im.options.lod) model.extensionsUsed.push_back("MSFT_lod");
  for (const tinygltf::Material& m : model.materials)
    if (m.extensions.count("KHR_materials_diffuse_transmission")) {
      model.extensionsUsed.push_back("KHR_materials_diffuse_transmission");
      break;
    }

  // Sample times: S keys over [0, duration], strictly increasing.
  std::vector<float> times(S);
  for (size_t k = 0; k < S; ++k)
    times[k] = static_cast<float>(im.options.duration_s * static_cast<double>(k) / static_cast<double>(S - 1));
  const int time_acc = bb.accessor(bb.view(times.data(), times.size() * 4), 0, S, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR);
  model.accessors[static_cast<size_t>(time_acc)].minValues = {times.front()};
  model.accessors[static_cast<size_t>(time_acc)].maxValues = {times.back()};

  // All rotation keys in one view, all translation keys in another; one accessor per joint.
  // With shared clips only the keys that are played are written: rot_slot[g] is joint g's
  // place in the view.
  std::vector<Quat> rot_keys;
  const std::vector<Quat>* rot_data = &im.rot;
  std::vector<size_t> rot_slot(im.total_joints);
  for (size_t j = 0; j < im.total_joints; ++j) rot_slot[j] = j;
  static_assert(sizeof(Quat) == 16, "glm::quat stored x, y, z, w (GLM_FORCE_XYZW_ONLY), as glTF wants");
  // Translation channels only where the local translation moves (grouped joints, leaves on
  // a group's later segments); elsewhere the node's rest translation stays.
  const float eps = 1e-5f;  // m (per metre of offset): below what float poses resolve on a tall tree
  // --shared-clips: a tree whose mesh (hence joint plan) an earlier tree has takes that
  // tree's keys: key_tree[t] is the tree whose keys tree t plays.
  std::vector<size_t> key_tree(im.trees.size());
  {
    std::map<size_t, size_t> first_of_mesh;
    for (size_t t = 0; t < im.trees.size(); ++t) {
      auto it = first_of_mesh.emplace(im.trees[t].mesh, t).first;
      key_tree[t] = im.options.shared_clips ? it->second : t;
      if (key_tree[t] != t) ++stats.shared_key_sets;
    }
  }
  std::vector<uint8_t> owns(im.total_joints, 1);
  for (size_t t = 0; t < im.trees.size(); ++t)
    if (key_tree[t] != t)
      for (size_t j = 0; j < im.trees[t].plan.joints.size(); ++j) owns[im.trees[t].first_joint + j] = 0;
  std::vector<uint8_t> moves(im.total_joints, 0);
  std::vector<size_t> moving_slot(im.total_joints, 0);
  std::vector<Vec3> moving;
  for (size_t j = 0; j < im.total_joints; ++j) {
    if (!owns[j]) continue;
    const Vec3* t = &im.trans[j * S];
    for (size_t k = 1; k < S && !moves[j]; ++k)
      if (glm::length(t[k] - t[0]) > eps * std::max(1.0f, glm::length(t[0]))) moves[j] = 1;
    if (moves[j]) {
      moving_slot[j] = moving.size() / S;
      moving.insert(moving.end(), t, t + S);
    }
  }
  if (im.options.shared_clips) {
    for (size_t j = 0; j < im.total_joints; ++j)
      if (owns[j]) {
        rot_slot[j] = rot_keys.size() / S;
        rot_keys.insert(rot_keys.end(), im.rot.begin() + std::ptrdiff_t(j * S), im.rot.begin() + std::ptrdiff_t((j + 1) * S));
      }
    rot_data = &rot_keys;
  }
  const int rot_view = bb.view(rot_data->data(), rot_data->size() * sizeof(Quat));
  const int trans_view = moving.empty() ? -1 : bb.view(moving.data(), moving.size() * sizeof(Vec3));

  tinygltf::Animation anim;
  // A looping clip ends in "-loop": Godot's importer (3 and 4) then sets the clip to loop
  // and strips the suffix; other clients keep the name.
  anim.name = im.options.loop ? "sway-loop" : "sway";
  // Output accessors per joint that owns keys, made once and reused by the trees sharing them.
  std::vector<int> rot_acc(im.total_joints, -1), trans_acc(im.total_joints, -1);
  for (size_t ti = 0; ti < im.trees.size(); ++ti) {
    const TreeEntry& e = im.trees[ti];
    const size_t nj = e.plan.joints.size();
    const int first_node = static_cast<int>(model.nodes.size());
    // Joint nodes with their rest local transforms.
    for (size_t j = 0; j < nj; ++j) {
      const auto& jt = e.plan.joints[j];
      tinygltf::Node node;
      node.name = joint_node_name(ti, jt);
      Rigid local;
      if (jt.parent < 0)
        local = to_gltf(e.rest[j]);
      else
        local = inverse(e.rest[static_cast<size_t>(jt.parent)]) * e.rest[j];
      node.translation = {local.t.x, local.t.y, local.t.z};
      node.rotation = {local.q.x, local.q.y, local.q.z, local.q.w};
      model.nodes.push_back(node);
    }
    int root_joint = -1;
    for (size_t j = 0; j < nj; ++j) {
      const int32_t p = e.plan.joints[j].parent;
      if (p < 0)
        root_joint = first_node + static_cast<int>(j);
      else
        model.nodes[static_cast<size_t>(first_node + p)].children.push_back(first_node + static_cast<int>(j));
    }
    TREESWAY_CHECK(root_joint >= 0, "a skeleton without a root joint");

    // Inverse bind matrices: inverse of each joint's rest global (tree frame, +y up).
    std::vector<float> ibm(nj * 16);
    for (size_t j = 0; j < nj; ++j) {
      const Rigid inv = inverse(to_gltf(e.rest[j]));
      Mat4 m = glm::mat4_cast(Quat(inv.q));
      m[3] = Vec4(Vec3(inv.t), 1.0f);
      // The last row must be exactly (0, 0, 0, 1) (the validator checks it).
      m[0][3] = m[1][3] = m[2][3] = 0.0f;
      std::memcpy(&ibm[j * 16], &m[0][0], 64);
    }
    tinygltf::Skin skin;
    skin.name = "tree" + std::to_string(ti) + "_skin";
    skin.inverseBindMatrices = bb.accessor(bb.view(ibm.data(), ibm.size() * 4), 0, nj, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4);
    for (size_t j = 0; j < nj; ++j) skin.joints.push_back(first_node + static_cast<int>(j));
    skin.skeleton = root_joint;
    model.skins.push_back(skin);

    // The tree node: placement (instance matrix converted to +y up), parent of the root joint.
    tinygltf::Node tree_node;
    tree_node.name = e.input.name.empty() ? "tree" + std::to_string(ti) : e.input.name;
    const Mat4& inst = e.input.instance;
    const Vec3 pos = to_gltf(Vec3(inst[3]));
    const Quat rq = glm::normalize(kToGltf * glm::quat_cast(Mat3(inst)) * glm::conjugate(kToGltf));
    tree_node.translation = {pos.x, pos.y, pos.z};
    tree_node.rotation = {rq.x, rq.y, rq.z, rq.w};
    tree_node.children.push_back(root_joint);
    nlohmann::json tx = {{"species", e.input.species},
                         {"seed", e.input.seed},
                         {"joints", nj},
                         {"segments", e.input.tree->skeleton.size()},
                         {"leaves", e.input.tree->leaves.count()},
                         {"leaf_flutter", to_string(e.plan.flutter)}};
    const SharedMesh& tm = im.meshes[e.mesh];
    if (tm.lod) {
      const LodOptions& lo = im.options.lod_options;
      tx["lod"] = {{"switch_distance_m", {tm.switch_distance_m[0], tm.switch_distance_m[1]}},
                   {"switch_height_px", {lo.switch_height_px[0], lo.switch_height_px[1]}},
                   {"screen_height_px", lo.screen_height_px},
                   {"fov_deg", lo.fov_deg}};
      auto imp = impostor_image_of.find(e.mesh);
      if (imp != impostor_image_of.end()) tx["impostor_image"] = imp->second;
    }
    tree_node.extras = to_value(tx);
    const int tree_node_index = static_cast<int>(model.nodes.size());
    model.nodes.push_back(tree_node);
    tinygltf::Node mesh_node;
    mesh_node.name = tree_node.name + (tm.lod ? " mesh_LOD0" : " mesh");
    mesh_node.mesh = tm.gltf_mesh;
    mesh_node.skin = static_cast<int>(model.skins.size() - 1);
    const int mesh_node_index = static_cast<int>(model.nodes.size());
    model.nodes.push_back(mesh_node);
    if (tm.lod) {
      // Levels 1 and 2: nodes of their own with the same skin (so the same clip moves them),
      // not in the scene (a client without MSFT_lod would draw all three on top of each
      // other), listed by the full mesh node's MSFT_lod with the screen coverage (share of
      // the screen's height) each level is drawn down to (docs/gltf.md "Levels of detail").
      tinygltf::Value::Array ids;
      for (int level = 0; level < 2; ++level) {
        tinygltf::Node lod_node;
        lod_node.name = tree_node.name + " mesh_LOD" + std::to_string(level + 1);
        lod_node.mesh = tm.gltf_lod_mesh[level];
        lod_node.skin = mesh_node.skin;
        ids.push_back(tinygltf::Value(static_cast<int>(model.nodes.size())));
        model.nodes.push_back(lod_node);
      }
      const LodOptions& lo = im.options.lod_options;
      tinygltf::Value::Object msft_lod;
      msft_lod["ids"] = tinygltf::Value(std::move(ids));
      tinygltf::Node& full = model.nodes[static_cast<size_t>(mesh_node_index)];
      full.extensions["MSFT_lod"] = tinygltf::Value(std::move(msft_lod));
      const double h = static_cast<double>(lo.screen_height_px);
      full.extras = to_value(nlohmann::json{{"MSFT_screencoverage", {lo.switch_height_px[0] / h, lo.switch_height_px[1] / h, 0.0}}});
    }
    if (model.scenes.empty()) model.scenes.emplace_back();
    model.scenes[0].nodes.push_back(tree_node_index);
    model.scenes[0].nodes.push_back(mesh_node_index);
    if (ti == 0) stats.leaf_flutter = to_string(e.plan.flutter);

    for (size_t j = 0; j < nj; ++j) {
      const size_t g = im.trees[key_tree[ti]].first_joint + j;  // the joint whose keys this one plays
      if (rot_acc[g] < 0)
        rot_acc[g] = bb.accessor(rot_view, rot_slot[g] * S * sizeof(Quat), S, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
      tinygltf::AnimationSampler rs;
      rs.input = time_acc;
      rs.interpolation = "LINEAR";
      rs.output = rot_acc[g];
      anim.samplers.push_back(rs);
      tinygltf::AnimationChannel rc;
      rc.sampler = static_cast<int>(anim.samplers.size() - 1);
      rc.target_node = first_node + static_cast<int>(j);
      rc.target_path = "rotation";
      anim.channels.push_back(rc);
      if (moves[g]) {
        tinygltf::AnimationSampler ts;
        ts.input = time_acc;
        ts.interpolation = "LINEAR";
        if (trans_acc[g] < 0)
          trans_acc[g] = bb.accessor(trans_view, moving_slot[g] * S * sizeof(Vec3), S, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
        ts.output = trans_acc[g];
        anim.samplers.push_back(ts);
        tinygltf::AnimationChannel tc;
        tc.sampler = static_cast<int>(anim.samplers.size() - 1);
        tc.target_node = first_node + static_cast<int>(j);
        tc.target_path = "translation";
        anim.channels.push_back(tc);
      }
    }
  }
  stats.channels = anim.channels.size();
  model.animations.push_back(std::move(anim));
  model.defaultScene = 0;
  // The clip's frame range at the export's rate: Blender's importer keys the clip from frame
  // 0 at its scene rate and keeps its own range (1 .. 250), and turns scene extras into the
  // scene's custom properties, from which docs/gltf.md sets the range in one line.
  const auto last_frame = static_cast<int>(std::lround(im.options.duration_s * im.options.fps));
  model.scenes[0].extras = to_value(nlohmann::json{{"clip_fps", im.options.fps},
                                                   {"clip_frame_start", 0},
                                                   {"clip_frame_end", last_frame},
                                                   {"clip_seconds", im.options.duration_s}});

  nlohmann::json extras = nlohmann::json::parse(im.asset_extras);
  extras["treesway_export"] = {{"duration_s", im.options.duration_s},
                               {"fps", im.options.fps},
                               {"samples", S},
                               {"loop", im.options.loop},
                               {"loop_residual_deg", stats.loop_residual_deg},
                               {"loop_residual_joint", stats.loop_residual_joint},
                               {"max_joints", im.options.max_joints},
                               {"joint_budget", im.options.joint_budget},
                               {"leaf_flutter_requested", to_string(im.options.leaf_flutter)},
                               {"shared_clips", im.options.shared_clips},
                               {"lod", im.options.lod},
                               {"axes", "glTF +y up; converted from treesway +z up by (x, y, z) -> (x, z, -y)"}};
  model.asset.extras = to_value(extras);

  tinygltf::TinyGLTF gltf;
  if (binary) {
    AtomicFile out(path, true);
    if (!gltf.WriteGltfSceneToStream(&model, out.stream(), false, true))
      throw RuntimeError("could not serialise the glTF model for '" + path.string() + "'");
    out.commit();
    stats.bytes = std::filesystem::file_size(path);
  } else {
    // .gltf + .bin: tinygltf writes a buffer with a file uri only through its own file I/O,
    // so we serialise the JSON with the data held aside, point the buffer at the .bin and
    // write both files atomically ourselves.
    std::filesystem::path bin_path = path;
    bin_path.replace_extension(".bin");
    std::vector<unsigned char> data;
    data.swap(model.buffers[0].data);
    std::ostringstream json_text;
    if (!gltf.WriteGltfSceneToStream(&model, json_text, false, false))
      throw RuntimeError("could not serialise the glTF model for '" + path.string() + "'");
    nlohmann::json doc = nlohmann::json::parse(json_text.str());
    doc["buffers"][0]["uri"] = bin_path.filename().string();
    doc["buffers"][0]["byteLength"] = data.size();
    AtomicFile bin(bin_path, true), js(path, false);
    bin.stream().write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    js.stream() << doc.dump(1) << '\n';
    bin.commit();
    try {
      js.commit();
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(bin_path, ec);
      throw;
    }
    stats.bytes = std::filesystem::file_size(path) + std::filesystem::file_size(bin_path);
  }
  return stats;
}

}  // namespace treesway
