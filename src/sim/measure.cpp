#include "treesway/sim/measure.h"

#include <algorithm>
#include <cmath>

#include "treesway/core/parallel.h"
#include "treesway/sim/scene.h"

namespace treesway {

size_t top_segment(const Skeleton& rest) {
  const size_t n = rest.size();
  if (n == 0) return 0;
  float top = rest.tip(0).z;
  for (size_t i = 1; i < n; ++i) top = std::max(top, rest.tip(i).z);
  const Vec3 root = rest.base[0];
  const float floor_z = top - 0.05f * std::max(top - root.z, 0.0f);
  size_t best = 0;
  float best_r2 = INFINITY;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 t = rest.tip(i);
    if (t.z < floor_z) continue;
    const float dx = t.x - root.x, dy = t.y - root.y, r2 = dx * dx + dy * dy;
    if (r2 < best_r2) best_r2 = r2, best = i;
  }
  return best;
}

Vec3 segment_tip(const Skeleton& rest, const Pose& pose, size_t i) {
  return pose.base[i] + (pose.rotation[i] * Vec3(0.0f, 0.0f, 1.0f)) * rest.length[i];
}

Vec3 tip_displacement(const Skeleton& rest, const Pose& pose, size_t i) {
  return segment_tip(rest, pose, i) - rest.tip(i);
}

Vec3 segment_tip_world(const Scene& scene, size_t tree, size_t segment) {
  const Vec3 p = segment_tip(scene.tree(tree).skeleton, scene.pose(tree), segment);
  return Vec3(scene.instance_matrix(tree) * Vec4(p, 1.0f));
}

Vec3 top_displacement_world(const Scene& scene, size_t tree, size_t top) {
  const Skeleton& s = scene.tree(tree).skeleton;
  if (top == SIZE_MAX) top = top_segment(s);
  return Mat3(scene.instance_matrix(tree)) * tip_displacement(s, scene.pose(tree), top);
}

BendMeter::BendMeter(const Skeleton& rest) : parent_(rest.parent), rest_rel_(rest.size()) {
  level_.resize(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) {
    const int32_t j = rest.parent[i];
    const Quat r = j >= 0 ? glm::conjugate(rest.rotation[size_t(j)]) * rest.rotation[i] : rest.rotation[i];
    rest_rel_[i] = glm::normalize(r);
    level_[i] = rest.level(i);
    levels_ = std::max<size_t>(levels_, size_t(level_[i]) + 1);
  }
}

BendStats BendMeter::measure(const Pose& pose, double limit_rad, int threads) const {
  // The bend of segment i is the angle of d = conj(rest_rel) * pose_rel, 2 acos(|d.w| / |d|);
  // d.w is the 4-D dot product of the two quaternions and |d| = |pose_rel| (rest_rel is unit).
  // So the largest bend is the smallest cosine c = |d.w| / |d|, found without an acos per
  // segment, and "at the limit" is c <= cos(0.999 limit / 2).
  const size_t n = parent_.size();
  const double c_limit = limit_rad > 0.0 ? std::cos(0.5 * 0.999 * limit_rad) : -1.0;
  struct Part {
    double min_c = 2.0;
    size_t arg = 0;
    std::vector<size_t> by_level;
  };
  // Fixed blocks, independent of the thread count: the partial results are reduced in block
  // order, so ties and counts come out the same at any thread count.
  constexpr size_t kBlock = 4096;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<Part> parts(blocks);
  parallel_for(blocks, threads, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      Part& p = parts[b];
      p.by_level.assign(levels_, 0);
      const size_t e = std::min(n, (b + 1) * kBlock);
      for (size_t i = b * kBlock; i < e; ++i) {
        const int32_t j = parent_[i];
        const Quat q = j >= 0 ? glm::conjugate(pose.rotation[size_t(j)]) * pose.rotation[i] : pose.rotation[i];
        const Quat& r = rest_rel_[i];
        const double dot = double(r.w) * q.w + double(r.x) * q.x + double(r.y) * q.y + double(r.z) * q.z;
        const double len = std::sqrt(double(q.w) * q.w + double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z);
        const double c = std::min(1.0, std::abs(dot) / std::max(1e-12, len));
        if (c < p.min_c) p.min_c = c, p.arg = i;
        if (c <= c_limit) ++p.by_level[level_[i]];
      }
    }
  });
  BendStats s;
  s.at_limit_by_level.assign(levels_, 0);
  double min_c = 2.0;
  for (const Part& p : parts) {
    if (p.min_c < min_c) min_c = p.min_c, s.max_segment = p.arg;
    for (size_t l = 0; l < levels_; ++l) s.at_limit_by_level[l] += p.by_level[l];
  }
  for (size_t c : s.at_limit_by_level) s.at_limit += c;
  s.max_rad = n ? 2.0 * std::acos(std::min(1.0, min_c)) : 0.0;
  return s;
}

}  // namespace treesway
