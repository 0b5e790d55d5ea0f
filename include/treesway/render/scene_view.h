// Glue between a simulated Scene (sim/scene.h) and the Renderer: one species template per
// distinct rest tree (trees that share a Tree share its meshes), one renderer tree per scene
// tree, and the per-frame pose upload.
#pragma once

#include "treesway/render/renderer.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/mesh.h"

namespace treesway::render {

/// Adds every tree of `scene` to `renderer` (after clearing it). Renderer tree i = scene tree i.
/// With `levels_of_detail` and more than one tree, each template also gets its LOD1 and LOD2
/// meshes (tree/lod.h; LOD2's card texture baked by render/lod_bake.h), built once here.
void add_scene(Renderer& renderer, const Scene& scene, const BarkMeshOptions& bark = {}, bool levels_of_detail = true);
/// Gives species `species` of `renderer` (added from `tree`, `bark` and `leaf_model`) its LOD1
/// and LOD2 meshes (tree/lod.h) on the same skeleton, LOD2's cluster cards textured by the
/// renderer from the full leaves (render/lod_bake.h), as add_scene does for each template.
/// Throws RuntimeError where they cannot be built (no meshoptimizer: the browser build).
void add_species_levels(Renderer& renderer, size_t species, const Tree& tree, const Mesh& bark, const Mesh& leaf_model,
                        const SpeciesLook& look);
/// Points the renderer at the scene's current poses (Renderer::set_pose_source): each render()
/// reads them for the trees it draws. `scene` must outlive the renderer's use of it (until
/// the next add_scene, set_pose_source or clear).
void update_poses(Renderer& renderer, const Scene& scene);

}  // namespace treesway::render
