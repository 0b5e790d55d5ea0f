// Culling and level-of-detail choice (render/level_choice.h).
#include "render/level_choice.h"

#include <algorithm>
#include <cmath>

namespace treesway::render {

std::array<Vec4, 6> frustum_planes(const Mat4& vp) {
  const Mat4 t = glm::transpose(vp);
  std::array<Vec4, 6> p = {t[3] + t[0], t[3] - t[0], t[3] + t[1], t[3] - t[1], t[3] + t[2], t[3] - t[2]};
  for (auto& q : p) q /= std::max(glm::length(Vec3(q)), 1e-20f);
  return p;
}

bool sphere_inside(const std::array<Vec4, 6>& planes, const Vec3& c, float r) {
  for (const auto& q : planes)
    if (glm::dot(Vec3(q), c) + q.w < -r) return false;
  return true;
}

bool capsule_inside(const std::array<Vec4, 6>& planes, const Vec3& a, const Vec3& b, float r) {
  for (const auto& q : planes)
    if (std::max(glm::dot(Vec3(q), a), glm::dot(Vec3(q), b)) + q.w < -r) return false;
  return true;
}

int pick_levels(const LodOptions& lod, const std::array<bool, kDetailLevels>& have, float px, LevelPick out[2]) {
  std::array<int, kDetailLevels> avail{};
  int n = 0;
  for (int l = 0; l < static_cast<int>(kDetailLevels); ++l)
    if (have[static_cast<size_t>(l)]) avail[static_cast<size_t>(n++)] = l;
  if (lod.pin >= 0) {
    int l = 0;
    for (int k = 0; k < n; ++k)
      if (avail[static_cast<size_t>(k)] <= lod.pin) l = avail[static_cast<size_t>(k)];
    out[0] = LevelPick{l, 0.0f, 1.0f};
    return 1;
  }
  const float start[kDetailLevels] = {0.0f, lod.lod1_px, lod.lod2_px, lod.impostor_px};
  int cur = avail[0];
  for (int k = 1; k < n; ++k)
    if (px < start[avail[static_cast<size_t>(k)]]) cur = avail[static_cast<size_t>(k)];
  const float f = std::max(lod.fade, 0.0f);
  if (f > 0.0f && px > 0.0f) {
    const float band = std::log1p(f);
    for (int k = 1; k < n; ++k) {
      const int fine = avail[static_cast<size_t>(k - 1)], coarse = avail[static_cast<size_t>(k)];
      const float t = std::log(px / start[coarse]) / band;  // -1 .. 1 across the band
      if (t > -1.0f && t < 1.0f) {
        const float w = 0.5f * (t + 1.0f);  // share of the finer level
        out[0] = LevelPick{fine, 0.0f, w};
        out[1] = LevelPick{coarse, w, 1.0f};
        return 2;
      }
    }
  }
  out[0] = LevelPick{cur, 0.0f, 1.0f};
  return 1;
}

}  // namespace treesway::render
