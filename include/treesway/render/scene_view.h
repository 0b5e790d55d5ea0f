// Glue between a simulated Scene (sim/scene.h) and the Renderer: one species template per
// distinct rest tree (trees that share a Tree share its meshes), one renderer tree per scene
// tree, and the per-frame pose upload.
#pragma once

#include <functional>

#include "treesway/render/renderer.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/lod.h"
#include "treesway/tree/mesh.h"

namespace treesway::render {

/// Builds a template's levels of detail from its tree, full bark mesh and leaf model
/// (build_tree_lods with default LodOptions when empty).
using LodBuilder = std::function<TreeLods(const Tree& tree, const Mesh& full_bark, const Mesh& leaf_model)>;

/// Adds every tree of `scene` to `renderer` (after clearing it). Renderer tree i = scene tree i.
/// With `levels_of_detail` and more than one tree, each template also gets its LOD1 and LOD2
/// meshes (tree/lod.h, or `build_lods`; LOD2's card texture baked by render/lod_bake.h), built
/// once here; in a build without meshoptimizer (lod_meshes_available() false) there are none and
/// full detail reaches down to the impostors. A failure while building or uploading a
/// template's levels throws RuntimeError naming the template (its species, seed and first scene
/// tree) and the cause; the renderer is left cleared.
void add_scene(Renderer& renderer, const Scene& scene, const BarkMeshOptions& bark = {}, bool levels_of_detail = true,
               const LodBuilder& build_lods = {});
/// Gives species `species` of `renderer` (added from `tree`) its LOD1 and LOD2 meshes `lods`
/// (build_tree_lods on the same tree), LOD2's cluster cards textured by the renderer from the
/// full leaves (render/lod_bake.h): what add_scene does for each template.
void add_species_levels(Renderer& renderer, size_t species, const Tree& tree, const TreeLods& lods,
                        const SpeciesLook& look);
/// Points the renderer at the scene's current poses (Renderer::set_pose_source): each render()
/// reads them for the trees it draws. `scene` must outlive the renderer's use of it (until
/// the next add_scene, set_pose_source or clear).
void update_poses(Renderer& renderer, const Scene& scene);

}  // namespace treesway::render
