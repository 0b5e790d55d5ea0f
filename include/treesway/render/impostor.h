// Impostor atlases: a species drawn from a fixed ring of horizontal views by the renderer
// itself, as colour, normal and depth images. The renderer draws far trees as camera-facing
// cards textured from it (docs/rendering.md, "Impostors"); exporters can write its images.
#pragma once

#include "treesway/core/image.h"
#include "treesway/render/renderer.h"

namespace treesway::render {

/// `views` cells side by side, each `cell_width` x `cell_height` pixels; cell k is the tree
/// seen from azimuth 360 k / views degrees (counter-clockwise from the tree frame's +x,
/// looking back at the trunk, +z up), orthographic, in its rest pose, unlit.
/// Pixel (x, y) of cell k (rows top to bottom) shows the point at height
/// bottom_m + (1 - (y + 0.5) / cell_height) x height_m on the trunk's axis, moved sideways by
/// ((x + 0.5) / cell_width x 2 - 1) x half_width_m along the view's right.
struct ImpostorAtlas {
  int views = 0, cell_width = 0, cell_height = 0;
  float half_width_m = 0.0f;  ///< half the card's width: the tree's largest distance from its axis
  float bottom_m = 0.0f, height_m = 0.0f;  ///< the card's rest bottom (tree frame z) and height
  Image color;   ///< RGBA: albedo (linear as the shaders use it), alpha = coverage (0 or 255)
  Image normal;  ///< RGBA: tree-frame normal x 0.5 + 0.5, alpha = crown sky visibility
  Image depth;   ///< RGBA: R depth across the tree (0 near half_width_m before the axis, 128 on it,
                 ///< 255 half_width_m behind), G 255 on leaves / 0 on bark, B 0, A = coverage
};

/// Bakes the atlas of one tree with a renderer of its own (a GL 3.3 context must be current):
/// what Renderer::impostor_atlas gives for a species added with these meshes and look.
ImpostorAtlas bake_impostor_atlas(const Tree& tree, const Mesh& bark, const Mesh& leaf_model, const SpeciesLook& look = {},
                                  const RendererOptions& options = {});

}  // namespace treesway::render
