// Which trees a frame draws and at which level of detail (internal header, no GL): frustum
// tests of bounding spheres and shadow capsules, and the level(s) for a projected size.
#pragma once

#include <array>

#include "treesway/core/math.h"
#include "treesway/render/renderer.h"

namespace treesway::render {

/// Planes (a, b, c, d) of a view-projection's frustum, normalised, inside where a x + b y +
/// c z + d >= 0 (Gribb & Hartmann 2001).
std::array<Vec4, 6> frustum_planes(const Mat4& view_proj);

/// Whether the sphere (c, r) is not wholly outside any plane.
bool sphere_inside(const std::array<Vec4, 6>& planes, const Vec3& c, float r);

/// The capsule from a to b of radius r: outside a plane only if both ends are.
bool capsule_inside(const std::array<Vec4, 6>& planes, const Vec3& a, const Vec3& b, float r);

struct LevelPick {
  int level = 0;
  float lo = 0.0f, hi = 1.0f;  ///< dither range kept
};

/// The level(s) of a tree with projected height `px` (LodOptions) among those it `have`s: one,
/// or two in a cross-fade band (the finer keeps dither values below w, the coarser the rest).
/// Returns how many of `out` it filled.
int pick_levels(const LodOptions& lod, const std::array<bool, kDetailLevels>& have, float px, LevelPick out[2]);

}  // namespace treesway::render
