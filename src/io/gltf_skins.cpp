// Skins and nodes of the glTF trees: per tree the joint nodes (rest local transforms, the
// joint hierarchy), a skin with its inverse bind matrices, the tree node carrying the
// placement and extras, and the skinned mesh node (a scene root, as the validator wants).
#include <cstring>

#include "io/gltf_writer.h"
#include "treesway/core/error.h"

namespace treesway {

using namespace gltf;

int GltfWriter::Impl::add_tree_nodes(BufferBuilder& bb, size_t ti, const std::map<size_t, int>& impostor_image) const {
  tinygltf::Model& model = *bb.model;
  const TreeEntry& e = trees[ti];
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
  const SharedMesh& tm = meshes[e.mesh];
  if (tm.lod) {
    tx["lod"] = lod_extras(tm, options.lod_options);
    auto imp = impostor_image.find(e.mesh);
    if (imp != impostor_image.end()) tx["impostor_image"] = imp->second;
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
  if (tm.lod) add_lod_nodes(model, tree_node.name, mesh_node_index, tm, options.lod_options);
  if (model.scenes.empty()) model.scenes.emplace_back();
  model.scenes[0].nodes.push_back(tree_node_index);
  model.scenes[0].nodes.push_back(mesh_node_index);
  return first_node;
}

}  // namespace treesway
