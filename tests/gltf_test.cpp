// glTF export: round trip through tinygltf (the library writes, tinygltf reads it back),
// skinning reproduces the poses we fed in, the loop seam, the joint cap, bad input.
#include "io/gltf_document.h"  // tinygltf, with its warnings silenced once; its implementation is in the library

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <set>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/gltf_joints.h"
#include "sim/sim_param_table.h"
#include "wind/wind_param_table.h"
#include "treesway/core/error.h"
#include "treesway/io/gltf_export.h"
#include "treesway/sim/pose.h"
#include "treesway/sim/scene.h"

namespace fs = std::filesystem;
using namespace treesway;

namespace {

// A small hand-built tree: a trunk of 6 segments and two laterals of 4 segments, each
// lateral carrying leaves. Rest frames come from local rotations chained base to tip.
struct Chain {
  std::vector<Quat> local;  // per segment: rotation relative to the parent segment
};

Tree make_tree(int trunk = 6, int lateral = 4, int leaves_per_segment = 2) {
  Tree tree;
  tree.seed = 7;
  Skeleton& sk = tree.skeleton;
  const int n = trunk + 2 * lateral;
  sk.resize(static_cast<size_t>(n));
  sk.branches.resize(3);
  sk.branches[0] = Branch{0, trunk, -1, -1, 0.0f, 0, false};
  sk.branches[1] = Branch{trunk, lateral, 2, 0, 1.0f, 1, true};
  sk.branches[2] = Branch{trunk + lateral, lateral, 4, 0, 1.0f, 1, true};
  for (int i = 0; i < n; ++i) {
    const auto s = static_cast<size_t>(i);
    const int b = i < trunk ? 0 : (i < trunk + lateral ? 1 : 2);
    const Branch& br = sk.branches[static_cast<size_t>(b)];
    sk.branch[s] = b;
    sk.parent[s] = i == br.first_segment ? br.parent_segment : i - 1;
    sk.length[s] = b == 0 ? 0.5f : 0.3f;
    sk.radius_base[s] = b == 0 ? 0.1f : 0.03f;
    sk.radius_tip[s] = sk.radius_base[s] * 0.9f;
    Quat local(1.0f, 0.0f, 0.0f, 0.0f);
    if (i == br.first_segment && b == 1) local = glm::angleAxis(0.8f, Vec3(1, 0, 0));
    if (i == br.first_segment && b == 2) local = glm::angleAxis(-0.7f, glm::normalize(Vec3(1, 1, 0)));
    if (i != br.first_segment) local = glm::angleAxis(0.05f * static_cast<float>(i), Vec3(0, 1, 0));
    const int p = sk.parent[s];
    if (p < 0) {
      sk.rotation[s] = local;
      sk.base[s] = Vec3(0.0f);
    } else {
      sk.rotation[s] = glm::normalize(sk.rotation[static_cast<size_t>(p)] * local);
      sk.base[s] = sk.tip(static_cast<size_t>(p));
    }
  }
  int nl = 0;
  for (int i = trunk; i < n; ++i) nl += leaves_per_segment;
  tree.leaves.resize(static_cast<size_t>(nl));
  int l = 0;
  for (int i = trunk; i < n; ++i)
    for (int k = 0; k < leaves_per_segment; ++k, ++l) {
      const auto li = static_cast<size_t>(l);
      tree.leaves.segment[li] = i;
      tree.leaves.position[li] = Vec3(0.02f, 0.0f, 0.1f + 0.1f * static_cast<float>(k));
      tree.leaves.rotation[li] = glm::angleAxis(1.0f + static_cast<float>(k), Vec3(0, 0, 1));
      tree.leaves.size[li] = 0.08f;
      tree.leaves.tint[li] = 0.0f;
      tree.leaves.phase[li] = 0.25f * static_cast<float>(k);
    }
  return tree;
}

// A pose: every segment bends about an axis by an angle that changes with t, chained from
// the root (forward kinematics); leaves flutter about their stalk.
Pose make_pose(const Tree& tree, double t) {
  const Skeleton& sk = tree.skeleton;
  Pose p = Pose::rest(tree);
  for (size_t i = 0; i < sk.size(); ++i) {
    const int par = sk.parent[i];
    const float a = 0.15f * static_cast<float>(std::sin(1.7 * t + 0.3 * static_cast<double>(i)));
    const Quat bend = glm::angleAxis(a, glm::normalize(Vec3(1.0f, 0.3f, 0.0f)));
    if (par < 0) {
      p.rotation[i] = glm::normalize(bend * sk.rotation[i]);
      p.base[i] = sk.base[i];
    } else {
      const auto pi = static_cast<size_t>(par);
      const Quat rest_local = glm::conjugate(sk.rotation[pi]) * sk.rotation[i];
      p.rotation[i] = glm::normalize(p.rotation[pi] * rest_local * bend);
      // Attach where the child sits on the parent in the rest pose, carried by the parent.
      const Vec3 rel = glm::conjugate(sk.rotation[pi]) * (sk.base[i] - sk.base[pi]);
      p.base[i] = p.base[pi] + p.rotation[pi] * rel;
    }
  }
  for (size_t l = 0; l < tree.leaves.count(); ++l)
    p.leaf_rotation[l] = glm::angleAxis(0.4f * static_cast<float>(std::sin(9.0 * t + static_cast<double>(l))), Vec3(0, 1, 0));
  return p;
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("treesway_gltf_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

GltfExportOptions small_options() {
  GltfExportOptions o;
  o.duration_s = 1.0;
  o.fps = 10.0;
  return o;
}

// Parses the file at `path` with tinygltf: a .glb as binary, anything else as JSON.
tinygltf::Model load_gltf(const fs::path& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = path.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                                             : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err << warn;
  return model;
}

// Writes `tree` with poses make_pose(t_k) (t = clip time) and loads it back.
tinygltf::Model write_and_load(const Tree& tree, const GltfExportOptions& o, const fs::path& path,
                               GltfExportStats* stats = nullptr, double time_offset = 0.0) {
  GltfWriter w(o);
  GltfTreeInput in;
  in.tree = &tree;
  in.name = "tree0 test";
  in.species = "test";
  in.seed = 7;
  w.add_tree(in);
  w.set_asset_extras(R"({"wind": {"mean_speed": 5.0}, "sim": {"solver": "beam"}})");
  const size_t S = gltf_sample_count(o);
  for (size_t k = 0; k < S; ++k) {
    const double t = o.duration_s * static_cast<double>(k) / static_cast<double>(S - 1);
    const Pose p = make_pose(tree, t + time_offset);
    w.add_sample(k, {&p});
  }
  const GltfExportStats s = w.write(path);
  if (stats) *stats = s;
  return load_gltf(path);
}

template <class T>
std::vector<T> read_accessor(const tinygltf::Model& m, int index, int components) {
  const auto& a = m.accessors[static_cast<size_t>(index)];
  const auto& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  const auto& b = m.buffers[static_cast<size_t>(v.buffer)];
  const size_t elem = sizeof(T) * static_cast<size_t>(components);
  const size_t stride = v.byteStride ? v.byteStride : elem;
  EXPECT_EQ((v.byteOffset + a.byteOffset) % 4, 0u) << "accessor " << index << " not 4-byte aligned";
  EXPECT_LE(v.byteOffset + a.byteOffset + stride * (a.count - 1) + elem, v.byteOffset + v.byteLength);
  EXPECT_LE(v.byteOffset + v.byteLength, b.data.size());
  std::vector<T> out(a.count * static_cast<size_t>(components));
  for (size_t i = 0; i < a.count; ++i)
    std::memcpy(&out[i * static_cast<size_t>(components)], &b.data[v.byteOffset + a.byteOffset + i * stride], elem);
  return out;
}

Mat4 node_local(const tinygltf::Node& n, const Quat* rot = nullptr, const Vec3* trans = nullptr) {
  Vec3 t(0.0f);
  Quat q(1.0f, 0.0f, 0.0f, 0.0f);
  if (n.translation.size() == 3) t = Vec3(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4) q = Quat(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                                       static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]));
  if (rot) q = *rot;
  if (trans) t = *trans;
  return glm::translate(Mat4(1.0f), t) * glm::mat4_cast(q);
}

// Globals of every node at animation key k (or the static node transforms when k < 0).
std::vector<Mat4> node_globals(const tinygltf::Model& m, int k) {
  std::vector<std::optional<Quat>> rot(m.nodes.size());
  std::vector<std::optional<Vec3>> tr(m.nodes.size());
  if (k >= 0) {
    const auto& anim = m.animations[0];
    for (const auto& ch : anim.channels) {
      const auto& s = anim.samplers[static_cast<size_t>(ch.sampler)];
      if (ch.target_path == "rotation") {
        const auto v = read_accessor<float>(m, s.output, 4);
        const size_t i = static_cast<size_t>(k) * 4;
        rot[static_cast<size_t>(ch.target_node)] = Quat(v[i + 3], v[i], v[i + 1], v[i + 2]);
      } else if (ch.target_path == "translation") {
        const auto v = read_accessor<float>(m, s.output, 3);
        const size_t i = static_cast<size_t>(k) * 3;
        tr[static_cast<size_t>(ch.target_node)] = Vec3(v[i], v[i + 1], v[i + 2]);
      }
    }
  }
  std::vector<Mat4> g(m.nodes.size(), Mat4(1.0f));
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children) parent[static_cast<size_t>(c)] = static_cast<int>(i);
  std::vector<char> done(m.nodes.size(), 0);
  std::function<Mat4(size_t)> global = [&](size_t i) -> Mat4 {
    if (done[i]) return g[i];
    const Mat4 local = node_local(m.nodes[i], rot[i] ? &*rot[i] : nullptr, tr[i] ? &*tr[i] : nullptr);
    g[i] = parent[i] < 0 ? local : global(static_cast<size_t>(parent[i])) * local;
    done[i] = 1;
    return g[i];
  };
  for (size_t i = 0; i < m.nodes.size(); ++i) global(i);
  return g;
}

// Skinned positions of primitive `prim` of the mesh node `mesh_node` at key k.
std::vector<Vec3> skinned_positions(const tinygltf::Model& m, size_t mesh_node, size_t prim, int k) {
  const auto& node = m.nodes[mesh_node];
  const auto& skin = m.skins[static_cast<size_t>(node.skin)];
  const auto& p = m.meshes[static_cast<size_t>(node.mesh)].primitives[prim];
  const auto pos = read_accessor<float>(m, p.attributes.at("POSITION"), 3);
  const auto joints = read_accessor<uint16_t>(m, p.attributes.at("JOINTS_0"), 4);
  const auto weights = read_accessor<float>(m, p.attributes.at("WEIGHTS_0"), 4);
  const auto ibm = read_accessor<float>(m, skin.inverseBindMatrices, 16);
  const auto g = node_globals(m, k);
  std::vector<Mat4> jm(skin.joints.size());
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    Mat4 inv;
    std::memcpy(&inv[0][0], &ibm[j * 16], 64);
    jm[j] = g[static_cast<size_t>(skin.joints[j])] * inv;
  }
  std::vector<Vec3> out(pos.size() / 3);
  for (size_t v = 0; v < out.size(); ++v) {
    const Vec4 x(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1.0f);
    Vec4 acc(0.0f);
    for (int c = 0; c < 4; ++c) acc += weights[v * 4 + c] * (jm[joints[v * 4 + c]] * x);
    out[v] = Vec3(acc);
  }
  return out;
}

Vec3 to_gltf(Vec3 p) { return Vec3(p.x, p.z, -p.y); }

}  // namespace

TEST(GltfExport, SampleCountCoversTheDurationAtTheRate) {
  GltfExportOptions o;
  o.duration_s = 2.0;
  o.fps = 30.0;
  EXPECT_EQ(gltf_sample_count(o), 61u);
  o.duration_s = 1.05;  // not a whole number of frames: the step shrinks to fit
  EXPECT_EQ(gltf_sample_count(o), 33u);
}

TEST(GltfExport, RoundTripThroughTinygltf) {
  const Tree tree = make_tree();
  GltfExportOptions o = small_options();
  o.leaf_flutter = LeafFlutterBake::None;
  const fs::path path = temp_dir() / "roundtrip.glb";
  GltfExportStats stats;
  const tinygltf::Model m = write_and_load(tree, o, path, &stats);
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.skins[0].joints.size(), tree.skeleton.size());  // a joint per segment
  EXPECT_EQ(stats.joints, tree.skeleton.size());
  EXPECT_EQ(fs::file_size(path), stats.bytes);
  ASSERT_EQ(m.animations.size(), 1u);
  const auto& anim = m.animations[0];
  size_t rotations = 0;
  for (const auto& ch : anim.channels) rotations += ch.target_path == "rotation";
  EXPECT_EQ(rotations, tree.skeleton.size());
  const size_t S = gltf_sample_count(o);
  for (const auto& s : anim.samplers) {
    EXPECT_EQ(s.interpolation, "LINEAR");
    const auto& in = m.accessors[static_cast<size_t>(s.input)];
    EXPECT_EQ(in.count, S);
    ASSERT_EQ(in.maxValues.size(), 1u);
    EXPECT_NEAR(in.maxValues[0], o.duration_s, 1e-6);
    EXPECT_EQ(in.minValues[0], 0.0);
    EXPECT_EQ(m.accessors[static_cast<size_t>(s.output)].count, S);
  }
  // Materials: bark with normal and occlusion maps; leaves cut out, double sided, with a
  // normal map and light through them; all textures embedded PNGs.
  ASSERT_EQ(m.materials.size(), 2u);  // one species: its bark and its leaves
  const auto& bark_mat = m.materials[0];
  EXPECT_GE(bark_mat.normalTexture.index, 0);
  EXPECT_GE(bark_mat.occlusionTexture.index, 0);
  EXPECT_GE(bark_mat.pbrMetallicRoughness.metallicRoughnessTexture.index, 0);
  EXPECT_EQ(m.materials[1].alphaMode, "MASK");
  EXPECT_TRUE(m.materials[1].doubleSided);
  EXPECT_GE(m.materials[1].normalTexture.index, 0);
  EXPECT_TRUE(m.materials[1].extensions.count("KHR_materials_diffuse_transmission"));
  EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_materials_diffuse_transmission"), m.extensionsUsed.end());
  EXPECT_TRUE(m.extensionsRequired.empty());  // clients without it still load the file
  ASSERT_EQ(m.images.size(), 5u);  // bark colour, occlusion-roughness, normal; leaf colour, normal
  for (const auto& img : m.images) {
    EXPECT_EQ(img.mimeType, "image/png");
    EXPECT_GT(img.width, 0);  // tinygltf decoded the embedded PNG
  }
  // COLOR_0 on bark and leaves: the crown's shading, in [0, 1], darker inside than out.
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      ASSERT_TRUE(p.attributes.count("COLOR_0"));
      const auto c = read_accessor<float>(m, p.attributes.at("COLOR_0"), 4);
      float lo = 1.0f, hi = 0.0f;
      for (size_t v = 0; v < c.size() / 4; ++v) {
        for (int k = 0; k < 4; ++k) {
          EXPECT_GE(c[v * 4 + k], 0.0f);
          EXPECT_LE(c[v * 4 + k], 1.0f);
        }
        lo = std::min(lo, c[v * 4 + 1]);
        hi = std::max(hi, c[v * 4 + 1]);
      }
      EXPECT_GT(hi - lo, 0.05f) << "crown shading varies";
    }
  // Every vertex: weights sum to 1, joints in range; POSITION bounds match the data.
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      const auto w = read_accessor<float>(m, p.attributes.at("WEIGHTS_0"), 4);
      const auto j = read_accessor<uint16_t>(m, p.attributes.at("JOINTS_0"), 4);
      for (size_t v = 0; v < w.size() / 4; ++v) {
        EXPECT_NEAR(w[v * 4] + w[v * 4 + 1] + w[v * 4 + 2] + w[v * 4 + 3], 1.0f, 1e-6f);
        for (int c = 0; c < 4; ++c) EXPECT_LT(j[v * 4 + c], m.skins[0].joints.size());
      }
      const auto& acc = m.accessors[static_cast<size_t>(p.attributes.at("POSITION"))];
      const auto pos = read_accessor<float>(m, p.attributes.at("POSITION"), 3);
      for (int c = 0; c < 3; ++c) {
        float lo = pos[static_cast<size_t>(c)], hi = lo;
        for (size_t v = 0; v < pos.size() / 3; ++v) {
          lo = std::min(lo, pos[v * 3 + c]);
          hi = std::max(hi, pos[v * 3 + c]);
        }
        EXPECT_EQ(acc.minValues[static_cast<size_t>(c)], lo);
        EXPECT_EQ(acc.maxValues[static_cast<size_t>(c)], hi);
      }
    }
  // Extras: the asset records the parameters, the tree node its species and seed.
  ASSERT_TRUE(m.asset.extras.IsObject());
  EXPECT_TRUE(m.asset.extras.Has("wind"));
  EXPECT_TRUE(m.asset.extras.Has("sim"));
  ASSERT_TRUE(m.asset.extras.Has("treesway_export"));
  EXPECT_EQ(m.asset.extras.Get("treesway_export").Get("samples").GetNumberAsInt(), static_cast<int>(S));
  bool found_tree = false;
  for (const auto& n : m.nodes)
    if (n.extras.IsObject() && n.extras.Has("species")) {
      found_tree = true;
      EXPECT_EQ(n.extras.Get("species").Get<std::string>(), "test");
      EXPECT_EQ(n.extras.Get("seed").GetNumberAsInt(), 7);
    }
  EXPECT_TRUE(found_tree);
  // +y up: the trunk grows along glTF +y.
  const auto& pos_acc = m.accessors[static_cast<size_t>(m.meshes[0].primitives[0].attributes.at("POSITION"))];
  EXPECT_GT(pos_acc.maxValues[1], 2.5);
}

TEST(GltfExport, SkinningReproducesThePosesFedIn) {
  // The strongest check of the skin: evaluate glTF skinning (node hierarchy x inverse bind
  // matrices x weights) at a key and compare with treesway's own skinning of the rest mesh.
  const Tree tree = make_tree();
  GltfExportOptions o = small_options();
  o.leaf_flutter = LeafFlutterBake::PerLeaf;
  const fs::path path = temp_dir() / "skinning.glb";
  const tinygltf::Model m = write_and_load(tree, o, path);
  size_t mesh_node = 0;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].skin >= 0) mesh_node = i;
  const Mesh bark = build_bark_mesh(tree.skeleton);
  const size_t S = gltf_sample_count(o);
  for (int k : {-1, 0, 4, static_cast<int>(S) - 1}) {
    const double t = k < 0 ? 0.0 : o.duration_s * k / static_cast<double>(S - 1);
    const Pose pose = k < 0 ? Pose::rest(tree) : make_pose(tree, t);
    const auto got = skinned_positions(m, mesh_node, 0, k);
    ASSERT_EQ(got.size(), bark.vertices.size());
    for (size_t v = 0; v < got.size(); ++v) {
      const MeshVertex& mv = bark.vertices[v];
      const int par = tree.skeleton.parent[mv.segment];
      const Vec4 x(mv.position, 1.0f);
      Vec4 want = mv.weight * (segment_skin_matrix(tree.skeleton, pose, mv.segment) * x);
      if (par >= 0) want += (1.0f - mv.weight) * (segment_skin_matrix(tree.skeleton, pose, static_cast<size_t>(par)) * x);
      else want = segment_skin_matrix(tree.skeleton, pose, mv.segment) * x;
      EXPECT_LT(glm::length(got[v] - to_gltf(Vec3(want))), 1e-4f) << "vertex " << v << " key " << k;
    }
    // Leaves with a joint each follow leaf_world_matrix (flutter included).
    const auto leaves = skinned_positions(m, mesh_node, 1, k);
    const Mesh model = build_leaf_model(0.5f, false);
    ASSERT_EQ(leaves.size(), tree.leaves.count() * model.vertices.size());
    for (size_t l = 0; l < tree.leaves.count(); ++l)
      for (size_t c = 0; c < model.vertices.size(); ++c) {
        const Vec3 want = Vec3(leaf_world_matrix(tree, pose, l) * Vec4(model.vertices[c].position, 1.0f));
        EXPECT_LT(glm::length(leaves[l * model.vertices.size() + c] - to_gltf(want)), 1e-4f) << "leaf " << l;
      }
  }
}

TEST(GltfExport, LoopSeamFirstAndLastKeysEqual) {
  const Tree tree = make_tree();
  GltfExportOptions o = small_options();
  o.loop = true;
  const fs::path path = temp_dir() / "loop.glb";
  // make_pose is not periodic over the clip: without the seam correction keys would differ.
  const tinygltf::Model m = write_and_load(tree, o, path);
  const auto& anim = m.animations[0];
  size_t checked = 0;
  double max_interior_change = 0.0;
  for (const auto& ch : anim.channels) {
    const auto& s = anim.samplers[static_cast<size_t>(ch.sampler)];
    const int comps = ch.target_path == "rotation" ? 4 : 3;
    const auto v = read_accessor<float>(m, s.output, comps);
    const size_t S = v.size() / static_cast<size_t>(comps);
    for (int c = 0; c < comps; ++c) EXPECT_EQ(v[static_cast<size_t>(c)], v[(S - 1) * comps + c]);
    for (size_t k = 1; k < S; ++k)
      for (int c = 0; c < comps; ++c)
        max_interior_change = std::max(max_interior_change, static_cast<double>(std::abs(v[k * comps + c] - v[(k - 1) * comps + c])));
    ++checked;
  }
  EXPECT_GT(checked, tree.skeleton.size() - 1);
  EXPECT_GT(max_interior_change, 1e-3);  // it still moves
  // Without loop the same poses give different first and last keys (the test can fail).
  o.loop = false;
  const tinygltf::Model m2 = write_and_load(tree, o, temp_dir() / "noloop.glb");
  const auto& s = m2.animations[0].samplers[1];
  const auto v = read_accessor<float>(m2, s.output, 4);
  const size_t S = v.size() / 4;
  float diff = 0.0f;
  for (int c = 0; c < 4; ++c) diff += std::abs(v[static_cast<size_t>(c)] - v[(S - 1) * 4 + c]);
  EXPECT_GT(diff, 1e-3f);
}

TEST(GltfExport, JointCapGroupsSegmentsAndKeepsTheHierarchy) {
  const Tree tree = make_tree();
  for (size_t cap : {1u, 2u, 3u, 5u, 9u, 13u, 100u}) {
    const GltfJointPlan plan = plan_gltf_joints(tree, cap, LeafFlutterBake::PerLeaf);
    EXPECT_LE(plan.joints.size(), cap);
    EXPECT_GE(plan.joints.size(), std::min<size_t>(cap, tree.skeleton.size()));
    for (size_t j = 0; j < plan.joints.size(); ++j) EXPECT_LT(plan.joints[j].parent, static_cast<int32_t>(j));
    // The joint of a segment's parent is the same joint or an ancestor of the segment's.
    for (size_t s = 0; s < tree.skeleton.size(); ++s) {
      const int p = tree.skeleton.parent[s];
      if (p < 0) continue;
      int a = plan.joint_of_segment[s];
      const int want = plan.joint_of_segment[static_cast<size_t>(p)];
      while (a >= 0 && a != want) a = plan.joints[static_cast<size_t>(a)].parent;
      EXPECT_EQ(a, want) << "cap " << cap << " segment " << s;
    }
    // Segment groups are contiguous runs of one branch.
    for (const auto& jt : plan.joints) {
      if (jt.kind != GltfJointPlan::Segments) continue;
      for (int32_t k = 1; k < jt.count; ++k)
        EXPECT_EQ(tree.skeleton.branch[static_cast<size_t>(jt.segment + k)], tree.skeleton.branch[static_cast<size_t>(jt.segment)]);
    }
  }
  // 14 segments, 16 leaves on 8 segments: per leaf needs 14 + 16, clusters 14 + 8.
  EXPECT_EQ(plan_gltf_joints(tree, 30, LeafFlutterBake::PerLeaf).flutter, LeafFlutterBake::PerLeaf);
  EXPECT_EQ(plan_gltf_joints(tree, 29, LeafFlutterBake::PerLeaf).flutter, LeafFlutterBake::Cluster);
  EXPECT_EQ(plan_gltf_joints(tree, 22, LeafFlutterBake::Cluster).flutter, LeafFlutterBake::Cluster);
  EXPECT_EQ(plan_gltf_joints(tree, 21, LeafFlutterBake::Cluster).flutter, LeafFlutterBake::None);
  EXPECT_EQ(plan_gltf_joints(tree, 0, LeafFlutterBake::PerLeaf).joints.size(), 30u);  // 0 = no cap

  GltfExportOptions o = small_options();
  o.max_joints = 4;
  const tinygltf::Model m = write_and_load(tree, o, temp_dir() / "capped.glb");
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.skins[0].joints.size(), 4u);
  for (const auto& p : m.meshes[0].primitives) {
    const auto j = read_accessor<uint16_t>(m, p.attributes.at("JOINTS_0"), 4);
    for (uint16_t x : j) EXPECT_LT(x, 4);
  }
  // Grouped joints whose tips drift need translation channels.
  size_t translations = 0;
  for (const auto& ch : m.animations[0].channels) translations += ch.target_path == "translation";
  EXPECT_GT(translations, 0u);
}

TEST(GltfExport, GltfPlusBinAndDeterminism) {
  const Tree tree = make_tree();
  const fs::path dir = temp_dir() / "textual";
  fs::create_directories(dir);
  const tinygltf::Model m = write_and_load(tree, small_options(), dir / "tree.gltf");
  EXPECT_TRUE(fs::exists(dir / "tree.bin"));
  EXPECT_EQ(m.buffers[0].uri, "tree.bin");
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_TRUE(e.path().filename().string()[0] != '.') << e.path();
  write_and_load(tree, small_options(), temp_dir() / "a.glb");
  write_and_load(tree, small_options(), temp_dir() / "b.glb");
  std::ifstream a(temp_dir() / "a.glb", std::ios::binary), b(temp_dir() / "b.glb", std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
}

TEST(GltfExport, BadInputIsRejected) {
  for (double d : {0.0, -1.0, std::nan("")}) {
    GltfExportOptions o;
    o.duration_s = d;
    EXPECT_THROW(validate(o), InputError) << d;
    EXPECT_THROW(GltfWriter{o}, InputError);
  }
  for (double f : {0.0, -30.0, 1e6}) {
    GltfExportOptions o;
    o.fps = f;
    EXPECT_THROW(validate(o), InputError) << f;
  }
  GltfExportOptions too_many;
  too_many.limits.max_frames = 10;
  EXPECT_THROW(validate(too_many), InputError);
  EXPECT_THROW(parse_leaf_flutter("sometimes"), InputError);
  try {
    GltfExportOptions o;
    o.duration_s = -2;
    validate(o);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--duration"), std::string::npos) << e.what();
  }

  const Tree tree = make_tree();
  auto writer_with_samples = [&](GltfWriter& w) {
    GltfTreeInput in;
    in.tree = &tree;
    w.add_tree(in);
    const Pose p = Pose::rest(tree);
    for (size_t k = 0; k < gltf_sample_count(small_options()); ++k) w.add_sample(k, {&p});
  };
  GltfWriter w(small_options());
  writer_with_samples(w);
  EXPECT_THROW(w.write(temp_dir() / "no_such_dir" / "x.glb"), RuntimeError);
  EXPECT_FALSE(fs::exists(temp_dir() / "no_such_dir"));
  EXPECT_THROW(w.write(temp_dir() / "tree.obj"), InputError);
  EXPECT_FALSE(fs::exists(temp_dir() / "tree.obj"));
}

// ---- export_scene_gltf: the real simulation behind the writer ----

namespace {
// Three birches: the preset's at the origin, the same tree (species and seed) at `second`,
// seed 2 at `third`.
SceneDesc three_birches(Vec3 second, Vec3 third) {
  SceneDesc desc = scene_from_preset("birch", 1);
  SceneTreeDesc b = desc.trees[0];
  b.position = second;
  SceneTreeDesc c = desc.trees[0];
  c.seed = 2;
  c.position = third;
  desc.trees.push_back(b);
  desc.trees.push_back(c);
  return desc;
}
}  // namespace

TEST(GltfSceneExport, LoopSeamWithTheSimulation) {
  const SceneDesc desc = scene_from_preset("birch", 1);
  GltfExportOptions o;
  o.duration_s = 1.0;
  o.fps = 10.0;
  o.loop = true;
  o.warmup_s = 0.5;  // short, so the seam correction has a real residual to remove
  o.leaf_flutter = LeafFlutterBake::Cluster;
  const fs::path path = temp_dir() / "birch_loop.glb";
  const GltfExportStats s = export_scene_gltf(desc, path, o);
  EXPECT_GT(s.loop_residual_deg, 0.0);
  EXPECT_LT(s.loop_residual_deg, 90.0);
  const tinygltf::Model m = load_gltf(path);
  const auto& anim = m.animations[0];
  double moved = 0.0;
  for (const auto& ch : anim.channels) {
    const auto& smp = anim.samplers[static_cast<size_t>(ch.sampler)];
    const int comps = ch.target_path == "rotation" ? 4 : 3;
    const auto v = read_accessor<float>(m, smp.output, comps);
    const size_t S = v.size() / static_cast<size_t>(comps);
    ASSERT_EQ(S, 11u);
    for (int c = 0; c < comps; ++c) ASSERT_EQ(v[static_cast<size_t>(c)], v[(S - 1) * comps + c]) << ch.target_node;
    for (int c = 0; c < comps; ++c) moved = std::max(moved, static_cast<double>(std::abs(v[5 * comps + c] - v[static_cast<size_t>(c)])));
  }
  EXPECT_GT(moved, 1e-4);  // the tree sways in the wind
  const auto& wind = m.asset.extras.Get("wind");
  EXPECT_DOUBLE_EQ(wind.Get("loop_period").GetNumberAsDouble(), 1.0);
  EXPECT_TRUE(m.asset.extras.Get("sim").Has("solver"));
  EXPECT_TRUE(m.asset.extras.Get("treesway_export").Get("loop").Get<bool>());
  // Every [wind] and [sim] key of the scene format is recorded under its file key.
  // (`beaufort` is not a parameter: it sets mean_speed, which is recorded.)
  for (const WindParamInfo& r : wind_param_table())
    if (std::string(r.key) != "beaufort") {
      EXPECT_TRUE(wind.Has(r.key)) << "extras.wind lacks " << r.key;
    }
  for (const sim::SimParamInfo& r : sim::sim_param_table())
    EXPECT_TRUE(m.asset.extras.Get("sim").Has(r.key)) << "extras.sim lacks " << r.key;
  EXPECT_DOUBLE_EQ(m.asset.extras.Get("sim").Get("max_bend").GetNumberAsDouble(), desc.sim.max_bend_deg);
}

TEST(GltfSceneExport, ForestIsOneFileWithANodePerTree) {
  SceneDesc desc = three_birches(Vec3(6.0f, 0.0f, 0.0f), Vec3(0.0f, 8.0f, 0.0f));
  desc.trees[1].yaw_deg = 90.0f;
  GltfExportOptions o;
  o.duration_s = 0.2;
  o.fps = 10.0;
  o.max_joints = 300;
  const fs::path path = temp_dir() / "forest.glb";
  const GltfExportStats s = export_scene_gltf(desc, path, o);
  EXPECT_EQ(s.trees, 3u);
  const tinygltf::Model m = load_gltf(path);
  EXPECT_EQ(m.skins.size(), 3u);
  for (const auto& skin : m.skins) EXPECT_LE(skin.joints.size(), 300u);
  EXPECT_EQ(m.meshes.size(), 2u);     // trees 0 and 1 share species and seed, hence the mesh
  EXPECT_EQ(m.materials.size(), 2u);  // one species: one bark and one leaf material for all
  std::vector<const tinygltf::Node*> trees;
  for (const auto& n : m.nodes)
    if (n.extras.IsObject() && n.extras.Has("species")) trees.push_back(&n);
  ASSERT_EQ(trees.size(), 3u);
  // Placement converted to +y up: treesway (6, 0, 0) -> glTF (6, 0, 0); (0, 8, 0) -> (0, 0, -8).
  EXPECT_NEAR(trees[1]->translation[0], 6.0, 1e-6);
  EXPECT_NEAR(trees[2]->translation[2], -8.0, 1e-6);
  EXPECT_EQ(trees[2]->extras.Get("seed").GetNumberAsInt(), 2);
  // Yaw about treesway +z is a turn about glTF +y.
  EXPECT_NEAR(std::abs(trees[1]->rotation[1]), std::sin(kPi / 4), 1e-5);
}

// The estimate made before simulating is near what the export writes, and an export over
// either limit is refused before anything is simulated or written, naming the flag.
TEST(GltfSceneExport, EstimateIsCloseAndLimitsRefuseBeforeWriting) {
  const SceneDesc desc = three_birches(Vec3(6.0f, 0.0f, 0.0f), Vec3(0.0f, 8.0f, 0.0f));
  GltfExportOptions o;
  o.duration_s = 0.2;
  o.fps = 10.0;
  o.max_joints = 300;
  const GltfExportEstimate e = estimate_scene_gltf(desc, o);
  EXPECT_EQ(e.trees, 3u);
  EXPECT_EQ(e.templates, 2u);
  EXPECT_EQ(e.samples, 3u);
  EXPECT_GT(e.simulation_bytes, 0u);
  EXPECT_GE(e.peak_bytes, e.simulation_bytes + e.output_bytes);
  const fs::path dir = temp_dir() / "limits";
  fs::create_directories(dir);
  const GltfExportStats s = export_scene_gltf(desc, dir / "ok.glb", o);
  EXPECT_EQ(s.estimated_bytes, e.output_bytes);
  EXPECT_GT(double(e.output_bytes), 0.67 * double(s.bytes));
  EXPECT_LT(double(e.output_bytes), 1.5 * double(s.bytes));
  fs::remove(dir / "ok.glb");

  GltfExportOptions small = o;
  small.max_output_bytes = s.bytes / 2;
  try {
    export_scene_gltf(desc, dir / "x.glb", small);
    ADD_FAILURE() << "an export over --max-output-mb was not refused";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("--max-output-mb"), std::string::npos) << err.what();
  }
  small = o;
  small.max_memory_bytes = e.peak_bytes / 2;
  try {
    export_scene_gltf(desc, dir / "x.glb", small);
    ADD_FAILURE() << "an export over --max-memory-mb was not refused";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("--max-memory-mb"), std::string::npos) << err.what();
  }
  EXPECT_TRUE(fs::is_empty(dir));
  small.max_memory_bytes = 0;  // no limit
  small.max_output_bytes = 0;
  EXPECT_NO_THROW(check_export_estimate(e, small, "the scene"));
}

// The peak memory estimate grows per tree by at least what each tree costs whatever its sway
// level: its simulation state and the writer's entry, whose joint plan maps every segment and
// every leaf of the tree to a joint (4 bytes each; 0.5 MB a tree in scenes/forest-10k.toml,
// where the estimate once missed it and said 5.6 GB for a 9.5 GB export: docs/gltf.md).
TEST(GltfSceneExport, MemoryEstimateCountsTheWritersPerTreeJointMaps) {
  GltfExportOptions o;
  o.duration_s = 0.2;
  o.fps = 10.0;
  o.leaf_flutter = LeafFlutterBake::None;  // as the forest exported: no leaf joints, a map entry per leaf still
  auto estimate = [&](size_t trees) {
    SceneDesc desc = scene_from_preset("birch", 1);
    desc.trees[0].sway_lod = SwayLod::trunk;  // little simulation state: the writer's share shows
    for (size_t i = 1; i < trees; ++i) {
      SceneTreeDesc t = desc.trees[0];
      t.position = Vec3(8.0f * float(i), 0.0f, 0.0f);
      desc.trees.push_back(t);
    }
    return estimate_scene_gltf(desc, o);
  };
  const GltfExportEstimate one = estimate(1), five = estimate(5);
  ASSERT_EQ(five.templates, 1u);
  const Tree& birch = *five.grown[0];
  const size_t maps = 4 * (birch.skeleton.size() + birch.leaves.count());
  EXPECT_GE(five.writer_tree_bytes, 5 * maps);
  EXPECT_LT(five.writer_tree_bytes, 5 * maps * 2);  // vectors grown by doubling hold up to twice their size
  const size_t per_tree = (five.peak_bytes - one.peak_bytes) / 4;
  const size_t state = (five.simulation_bytes - one.simulation_bytes) / 4;
  std::printf("birch at trunk level: %zu segments, %zu leaves; estimate per tree %.3f MB (simulation %.3f MB, joint maps %.3f MB)\n",
              birch.skeleton.size(), birch.leaves.count(), double(per_tree) / 1e6, double(state) / 1e6, double(maps) / 1e6);
  EXPECT_GE(per_tree, state + maps);
}

TEST(GltfSceneExport, CancelAndUnwritablePathLeaveNoFile) {
  const SceneDesc desc = scene_from_preset("birch", 1);
  GltfExportOptions o;
  o.duration_s = 1.0;
  o.fps = 10.0;
  const fs::path dir = temp_dir() / "cancel";
  fs::create_directories(dir);
  size_t calls = 0;
  EXPECT_THROW(export_scene_gltf(desc, dir / "x.glb", o, [&](size_t, size_t) { return ++calls < 3; }), Cancelled);
  EXPECT_TRUE(fs::is_empty(dir));
  // The path is checked before the simulation runs.
  EXPECT_THROW(export_scene_gltf(desc, dir / "missing" / "x.glb", o), RuntimeError);
  EXPECT_THROW(export_scene_gltf(desc, dir / "x.fbx", o), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(GltfExport, RefusesFilesBeyondTheGlbLimitBeforeSampling) {
  const Tree tall = make_tree(2000, 4, 2);  // 2008 segments
  GltfExportOptions o;
  o.duration_s = 1000.0;
  o.fps = 100.0;  // 100001 samples: 2008 joints x 1e5 keys x 28 bytes > 4 GiB
  o.limits.max_frames = 200000;
  o.leaf_flutter = LeafFlutterBake::None;
  GltfWriter w(o);
  GltfTreeInput in;
  in.tree = &tall;
  try {
    w.add_tree(in);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("4 GiB"), std::string::npos) << e.what();
  }
}

// The file's joint budget shared among trees by need: equal levels, a tree needing less
// leaves its share to the others, identical trees get identical caps, at least 1 each.
TEST(GltfExport, JointBudgetSharedByNeed) {
  EXPECT_EQ(share_joint_budget({3000, 3000}, 1024), (std::vector<size_t>{512, 512}));
  EXPECT_EQ(share_joint_budget({100, 3000, 3000}, 1024), (std::vector<size_t>{100, 462, 462}));
  EXPECT_EQ(share_joint_budget({100, 200}, 1024), (std::vector<size_t>{100, 200}));
  EXPECT_EQ(share_joint_budget({5, 5, 5}, 2), (std::vector<size_t>{1, 1, 1}));  // more trees than joints
  EXPECT_EQ(share_joint_budget({3000, 7}, 0), (std::vector<size_t>{3000, 7}));  // no budget
  const std::vector<size_t> need = {4000, 17, 2500, 4000, 900, 6000, 1200};
  const auto cap = share_joint_budget(need, 1024);
  size_t sum = 0;
  for (size_t i = 0; i < need.size(); ++i) {
    EXPECT_LE(cap[i], need[i]);
    sum += cap[i];
  }
  EXPECT_LE(sum, 1024u);
  EXPECT_GT(sum, 1024u - need.size());  // the level is the largest that fits
  EXPECT_EQ(cap[0], cap[3]);
}

// What `treesway export` writes by default: at most 1024 joints in the file (what Godot 3
// animates), shared among the trees; joint names whose numbers start with a zero (Godot 3
// strips zeros before digits, and "seg102" would become "seg12"); a looping clip named
// "sway-loop" (importers loop such clips); the clip's frame range in the scene's extras.
TEST(GltfSceneExport, DefaultsFitTheCheckedClients) {
  const SceneDesc desc = three_birches(Vec3(8.0f, 0.0f, 0.0f), Vec3(0.0f, 9.0f, 0.0f));
  GltfExportOptions o;
  o.duration_s = 0.2;
  o.fps = 10.0;
  o.loop = true;
  o.warmup_s = 0.1;
  EXPECT_EQ(o.joint_budget, 1024u);
  const fs::path path = temp_dir() / "defaults.glb";
  const GltfExportStats s = export_scene_gltf(desc, path, o);
  EXPECT_LE(s.joints, 1024u);
  EXPECT_GT(s.joints, 1000u);  // the budget is used, not wasted
  const tinygltf::Model m = load_gltf(path);
  ASSERT_EQ(m.skins.size(), 3u);
  EXPECT_EQ(m.skins[0].joints.size(), m.skins[1].joints.size());  // same tree, same cap, shared mesh
  EXPECT_EQ(m.meshes.size(), 2u);
  std::set<std::string> names;
  for (const auto& skin : m.skins)
    for (int j : skin.joints) {
      const std::string& n = m.nodes[static_cast<size_t>(j)].name;
      names.insert(n);
      const size_t digits = n.find_first_of("0123456789", n.find('_'));
      ASSERT_NE(digits, std::string::npos) << n;
      EXPECT_EQ(n[digits], '0') << n;
      EXPECT_GE(n.size() - digits, 6u) << n;
    }
  EXPECT_EQ(names.size(), s.joints);
  EXPECT_EQ(m.nodes[static_cast<size_t>(m.skins[0].joints[0])].name, "tree0_seg000000");
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].name, "sway-loop");
  const auto& sx = m.scenes[0].extras;
  EXPECT_EQ(sx.Get("clip_frame_start").GetNumberAsInt(), 0);
  EXPECT_EQ(sx.Get("clip_frame_end").GetNumberAsInt(), 2);
  EXPECT_DOUBLE_EQ(sx.Get("clip_fps").GetNumberAsDouble(), 10.0);
  EXPECT_FALSE(s.loop_residual_joint.empty());
  EXPECT_EQ(m.asset.extras.Get("treesway_export").Get("loop_residual_joint").Get<std::string>(), s.loop_residual_joint);
  // Without the budget every segment has its joint.
  o.joint_budget = 0;
  o.loop = false;
  const GltfExportStats all = export_scene_gltf(desc, path, o);
  EXPECT_GT(all.joints, 3000u);
}

// ---- Levels of detail (--lod) and shared clips (--shared-clips) ----

TEST(GltfExport, LevelsOfDetailShareTheSkinAndMoveLikeTheFullMesh) {
  const Tree tree = make_tree(8, 5, 3);
  GltfExportOptions o = small_options();
  o.lod = true;
  // The library has no GL: the card texture is given (the CLI bakes it with the renderer).
  Image cards(16, 32, 4);
  for (size_t i = 0; i < cards.pixels.size(); i += 4) cards.pixels[i + 1] = cards.pixels[i + 3] = uint8_t(i % 256);
  const Mesh bark = build_bark_mesh(tree.skeleton, o.bark);
  const TreeLods lods = build_tree_lods(tree, bark, build_leaf_model(0.5f, false), o.lod_options);
  GltfWriter w(o);
  GltfTreeInput in;
  in.tree = &tree;
  in.name = "tree0 test";
  in.species = "test";
  in.lods = &lods;
  in.card_texture = &cards;
  w.add_tree(in);
  const size_t S = gltf_sample_count(o);
  for (size_t k = 0; k < S; ++k) {
    const Pose p = make_pose(tree, double(k) / double(S - 1));
    w.add_sample(k, {&p});
  }
  const fs::path path = temp_dir() / "lod.glb";
  const GltfExportStats s = w.write(path);
  EXPECT_EQ(s.lod_triangles[0], lods.levels[1].triangles());
  EXPECT_EQ(s.lod_triangles[1], lods.levels[2].triangles());
  const tinygltf::Model m = load_gltf(path);
  EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "MSFT_lod"), m.extensionsUsed.end());
  // The full mesh node (in the scene) lists the two levels, which are not in the scene.
  int full = -1;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == "tree0 test mesh_LOD0") full = int(i);
  ASSERT_GE(full, 0);
  const tinygltf::Node& n0 = m.nodes[size_t(full)];
  ASSERT_TRUE(n0.extensions.count("MSFT_lod"));
  const auto& ids = n0.extensions.at("MSFT_lod").Get("ids");
  ASSERT_EQ(ids.ArrayLen(), 2u);
  ASSERT_EQ(n0.extras.Get("MSFT_screencoverage").ArrayLen(), 3u);
  const std::vector<int>& roots = m.scenes[0].nodes;
  for (int level = 1; level <= 2; ++level) {
    const auto li = size_t(ids.Get(level - 1).GetNumberAsInt());
    const tinygltf::Node& nl = m.nodes[li];
    EXPECT_EQ(nl.name, "tree0 test mesh_LOD" + std::to_string(level));
    EXPECT_EQ(nl.skin, n0.skin);
    EXPECT_EQ(std::find(roots.begin(), roots.end(), int(li)), roots.end());
    const auto& mesh = m.meshes[size_t(nl.mesh)];
    ASSERT_EQ(mesh.primitives.size(), 2u);  // bark and leaves (or cards)
    // Weights sum to 1 and joints exist, on both primitives.
    for (const auto& p : mesh.primitives) {
      const auto jw = read_accessor<float>(m, p.attributes.at("WEIGHTS_0"), 4);
      const auto jj = read_accessor<uint16_t>(m, p.attributes.at("JOINTS_0"), 4);
      for (size_t v = 0; v < jw.size() / 4; ++v) {
        ASSERT_NEAR(jw[v * 4] + jw[v * 4 + 1] + jw[v * 4 + 2] + jw[v * 4 + 3], 1.0f, 1e-6f);
        for (int c = 0; c < 4; ++c) ASSERT_LT(jj[v * 4 + c], m.skins[size_t(n0.skin)].joints.size());
      }
    }
    // Bark: each LOD vertex is a full-mesh vertex, and at every key it lands where that one does.
    const auto full_rest = read_accessor<float>(m, m.meshes[size_t(n0.mesh)].primitives[0].attributes.at("POSITION"), 3);
    const auto lod_rest = read_accessor<float>(m, mesh.primitives[0].attributes.at("POSITION"), 3);
    std::map<std::tuple<float, float, float>, size_t> index_of;
    for (size_t v = 0; v < full_rest.size() / 3; ++v) index_of[{full_rest[v * 3], full_rest[v * 3 + 1], full_rest[v * 3 + 2]}] = v;
    for (int k : {0, int(S / 2), int(S - 1)}) {
      const auto pf = skinned_positions(m, size_t(full), 0, k), pl = skinned_positions(m, li, 0, k);
      for (size_t v = 0; v < pl.size(); ++v) {
        auto it = index_of.find({lod_rest[v * 3], lod_rest[v * 3 + 1], lod_rest[v * 3 + 2]});
        ASSERT_NE(it, index_of.end()) << "LOD vertex " << v << " is not a full-mesh vertex";
        ASSERT_LT(glm::length(pl[v] - pf[it->second]), 1e-4f) << "level " << level << " key " << k;
      }
    }
  }
  // The cards' material: alpha-masked, its colour texture the card image.
  bool card_material = false;
  for (const auto& mat : m.materials)
    if (mat.name == "leaf cards test") {
      card_material = true;
      EXPECT_EQ(mat.alphaMode, "MASK");
      EXPECT_GE(mat.pbrMetallicRoughness.baseColorTexture.index, 0);
    }
  EXPECT_TRUE(card_material);
  // Without a card texture and without a baker, a tree with leaves cannot be written.
  GltfWriter bad(o);
  GltfTreeInput no_cards = in;
  no_cards.card_texture = nullptr;
  EXPECT_THROW(bad.add_tree(no_cards), RuntimeError);
}

TEST(GltfSceneExport, InstancesGetTheirOwnKeysUnlessSharedClips) {
  SceneDesc desc = scene_from_preset("birch", 1);
  desc.trees[0].params.ifs.depth = 2;  // a small birch: the test is about the keys
  SceneTreeDesc second = desc.trees[0];  // same species and seed: same mesh and joints
  second.position = Vec3(9.0f, 3.0f, 0.0f);
  second.yaw_deg = 40.0f;
  desc.trees.push_back(second);
  GltfExportOptions o;
  o.duration_s = 0.3;
  o.fps = 10.0;
  o.max_joints = 40;
  o.leaf_flutter = LeafFlutterBake::None;
  // The rotation output accessors of tree t's joint nodes, and their keys.
  auto keys = [](const tinygltf::Model& m, int tree) {
    std::vector<std::pair<int, std::vector<float>>> out;
    const std::string prefix = "tree" + std::to_string(tree) + "_seg";
    for (const auto& ch : m.animations[0].channels)
      if (ch.target_path == "rotation" && m.nodes[size_t(ch.target_node)].name.rfind(prefix, 0) == 0) {
        const int acc = m.animations[0].samplers[size_t(ch.sampler)].output;
        out.push_back({acc, read_accessor<float>(m, acc, 4)});
      }
    return out;
  };
  const fs::path own_path = temp_dir() / "own.glb", shared_path = temp_dir() / "shared_clips.glb";
  const GltfExportStats own_stats = export_scene_gltf(desc, own_path, o);
  EXPECT_EQ(own_stats.shared_key_sets, 0u);
  EXPECT_EQ(own_stats.simulated_trees, 2u);
  const tinygltf::Model own = load_gltf(own_path);
  const auto a = keys(own, 0), b = keys(own, 1);
  ASSERT_EQ(a.size(), 40u);
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t j = 0; j < a.size(); ++j) {
    EXPECT_NE(a[j].first, b[j].first);  // no accessor shared
    differ += a[j].second != b[j].second;
  }
  EXPECT_GT(differ, a.size() / 2) << "two instances swayed alike: each must have its own state";

  o.shared_clips = true;
  const GltfExportStats shared_stats = export_scene_gltf(desc, shared_path, o);
  EXPECT_EQ(shared_stats.shared_key_sets, 1u);
  EXPECT_EQ(shared_stats.simulated_trees, 1u) << "the second instance plays the first's keys: it need not be simulated";
  const tinygltf::Model sh = load_gltf(shared_path);
  const auto c = keys(sh, 0), d = keys(sh, 1);
  ASSERT_EQ(c.size(), d.size());
  for (size_t j = 0; j < c.size(); ++j) EXPECT_EQ(c[j].first, d[j].first);  // one set of keys for both
  // The first instance's own sway, simulated alone or beside the second: the same keys.
  for (size_t j = 0; j < c.size(); ++j) EXPECT_EQ(c[j].second, a[j].second) << "joint " << j;
  EXPECT_LT(shared_stats.bytes, own_stats.bytes);
  EXPECT_TRUE(sh.asset.extras.Get("treesway_export").Get("shared_clips").Get<bool>());
}
