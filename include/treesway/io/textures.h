// The one procedural texture generator (GL-free): species leaves and bark as 8-bit images,
// used by the renderer (uploaded as GL textures) and by the glTF and OBJ writers (embedded as
// PNG). Deterministic: a pure function of its arguments (hash-based noise, the same bytes on
// every machine and at any thread count); results above 128 px are kept in a small
// process-wide memo, as a renderer and an export of the same species ask for the same ones.
//
// Orientation (all images): rows run top to bottom and the texture coordinate v runs from the
// BOTTOM row (v = 0) to the top row (v = 1), as in OpenGL and OBJ. A leaf's stalk is at v = 0
// (the leaf model frame of skeleton.h: u across the blade, 0.5 on the midrib, v along it).
// Bark tiles in u (around a branch) and v (along it, one repeat per BarkMeshOptions::uv_scale_m).
// Normal maps are tangent space, +x along +u, +y along +v ("OpenGL" convention), 0.5 = 0.
// glTF puts v = 0 at the top row, so its writer flips the rows (gltf_texture_image).
#pragma once

#include <algorithm>
#include <cstdint>

#include "treesway/core/image.h"
#include "treesway/core/math.h"
#include "treesway/tree/appearance.h"

namespace treesway {

struct LeafTextures {
  /// RGBA: RGB a near-neutral detail map (veins lighter and yellower, mottling, a darker
  /// margin) whose mean over the blade is `mean`; the leaf colour (leaf_colors of
  /// appearance.h) multiplies it. A = the outline, antialiased over about one texel.
  Image albedo;
  /// RGBA: RGB the tangent-space normal (veins, the fold along the midrib, the blade's
  /// undulation); A = how much light the blade lets through (lamina 1, veins and stalk less).
  Image normal;
  Vec3 mean{0.8f};  ///< mean albedo RGB over the blade (alpha >= 0.5), linear 0..1
};

struct BarkTextures {
  Image albedo;  ///< RGB in the species' colour (its mean near `color`), tiling
  Image normal;  ///< RGB tangent-space normal, tiling
  /// RGB as glTF's occlusionTexture and metallicRoughnessTexture read it: R = occlusion of
  /// the furrows, G = roughness, B = metalness (0).
  Image orm;
  /// Birch only (else empty): the fissured dark bark of the trunk's base, albedo and normal;
  /// the renderer blends it in below bark_base_height_m.
  Image base_albedo, base_normal;
};

/// A leaf texture pair, `size` x `size` (a power of two, 16..4096). `aspect` is the card's
/// width / length (LeafParams::aspect) so the outline is drawn undistorted on the card.
/// `automatic` is drawn as ovate. Throws InputError on a bad size or aspect.
LeafTextures make_leaf_textures(LeafShape shape, float aspect, int size = 512, uint64_t seed = 1);
/// Bark textures, `size` x `size` (a power of two, 16..4096); `color` the mean bark colour
/// (TreeParams::bark_color). `automatic` is drawn as furrowed.
BarkTextures make_bark_textures(BarkPattern bark, const Vec3& color, int size = 512, uint64_t seed = 1);

/// How high the birch's dark, fissured base reaches on a tree of height `tree_height_m`.
inline float bark_base_height_m(float tree_height_m) { return std::min(2.5f, 0.12f * tree_height_m); }

/// RGB (not alpha) multiplied by `factor`, clamped to 0..255: a detail map tinted to a colour.
Image tint_image(const Image& image, const Vec3& factor);

/// The image as glTF wants it: rows flipped (glTF's v = 0 is the top row); for a normal map
/// also its green channel negated, so +y still points along +v.
Image gltf_texture_image(const Image& image, bool normal_map);

}  // namespace treesway
