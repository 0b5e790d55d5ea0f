#include "treesway/render/scene_view.h"

#include <unordered_map>

namespace treesway::render {

void add_scene(Renderer& renderer, const Scene& scene, const BarkMeshOptions& bark) {
  renderer.clear();
  // Scene::tree documents that instances of one species and seed share their rest Tree, so
  // the Tree's address identifies a template: its mesh is built and uploaded once.
  std::unordered_map<const Tree*, size_t> species_of;
  for (size_t i = 0; i < scene.tree_count(); ++i) {
    const Tree& t = scene.tree(i);
    auto it = species_of.find(&t);
    if (it == species_of.end()) {
      const auto& leaves = scene.desc().trees[i].params.leaves;
      const SpeciesLook look = species_look(scene.desc().trees[i].params);
      const size_t id = renderer.add_species(t, build_bark_mesh(t.skeleton, bark), build_leaf_model(leaves.aspect, leaves.crossed),
                                             look);
      it = species_of.emplace(&t, id).first;
    }
    renderer.add_tree(it->second, scene.instance_matrix(i));
  }
  update_poses(renderer, scene);
}

void update_poses(Renderer& renderer, const Scene& scene) {
  // No copy: render() reads the poses of the trees it draws, when it draws them.
  // An impostor reads the trunk alone: the solver's pose without the completion of the levels
  // it did not step (sway LOD) will do.
  renderer.set_pose_source([&scene](size_t i, bool trunk_only) -> const Pose* {
    if (i >= scene.tree_count()) return nullptr;
    return trunk_only ? &scene.simulated_pose(i) : &scene.pose(i);
  });
}

}  // namespace treesway::render
