// Internal: per-level interpolation of the TrunkParams, shared by the grower (tree/grow.cpp)
// and the chaos game (ifs/chaos_game.cpp) so the point cloud has the tree's proportions.
#pragma once

#include <algorithm>
#include <cmath>

#include "treesway/core/det_math.h"
#include "treesway/core/math.h"

namespace treesway::ifs {

// Radius fraction at t (0 base .. 1 tip) of a branch: (1 - taper) + taper (1 - t)^shape
// (TrunkParams::taper_shape). shape = 1 keeps the linear cone formula bit for bit.
inline float taper_at(float taper, float shape, float t) {
  if (shape == 1.0f) return 1.0f - taper * t;
  return (1.0f - taper) + taper * dm::pow(std::max(0.0f, 1.0f - t), shape);
}

inline float lerp_level(Vec2 v, int level, int depth) {
  const float u = depth > 0 ? std::clamp(float(level) / float(depth), 0.0f, 1.0f) : 0.0f;
  return v[0] + (v[1] - v[0]) * u;
}

}  // namespace treesway::ifs
