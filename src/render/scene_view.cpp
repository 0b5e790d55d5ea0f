#include "treesway/render/scene_view.h"

#include <string>
#include <unordered_map>

#include "treesway/core/error.h"
#include "treesway/render/lod_bake.h"
#include "treesway/tree/lod.h"

namespace treesway::render {

void add_scene(Renderer& renderer, const Scene& scene, const BarkMeshOptions& bark, bool levels_of_detail,
               const LodBuilder& build_lods) {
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
      const Mesh bark_mesh = build_bark_mesh(t.skeleton, bark);
      const Mesh leaf_model = build_leaf_model(leaves.aspect, leaves.crossed);
      const size_t id = renderer.add_species(t, bark_mesh, leaf_model, look);
      if (levels_of_detail && scene.tree_count() > 1 && (build_lods || lod_meshes_available())) {
        // LOD1 and LOD2 (tree/lod.h) on the same skeleton; LOD2's cluster cards textured by
        // the renderer from the full leaves (render/lod_bake.h). Without meshoptimizer (the
        // browser build) there are none: full detail reaches down to the impostors.
        try {
          add_species_levels(renderer, id, t,
                             build_lods ? build_lods(t, bark_mesh, leaf_model) : build_tree_lods(t, bark_mesh, leaf_model), look);
        } catch (const RuntimeError& e) {
          // Not silently a full-detail (or half-leveled) forest: say which template and why.
          renderer.clear();
          const SceneTreeDesc& d = scene.desc().trees[i];
          throw RuntimeError("levels of detail of tree template \"" + d.species + "\" (seed " + std::to_string(d.seed) +
                             ", scene tree " + std::to_string(i) + "): " + e.what());
        }
      }
      it = species_of.emplace(&t, id).first;
    }
    renderer.add_tree(it->second, scene.instance_matrix(i));
  }
  update_poses(renderer, scene);
}

void add_species_levels(Renderer& renderer, size_t species, const Tree& tree, const TreeLods& lods,
                        const SpeciesLook& look) {
  for (int l = 1; l < kLodLevels; ++l) {
    const LodLevel& L = lods.levels[static_cast<size_t>(l)];
    const Image card = L.cards ? bake_card_texture(tree, lods, look) : Image{};
    renderer.set_species_level(species, l == 1 ? DetailLevel::lod1 : DetailLevel::lod2, L.bark, L.leaves, L.leaf_model,
                               lod_look(look, lods, l), L.cards ? &card : nullptr);
  }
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
