#include "treesway/sim/measure.h"
#include "treesway/core/det_math.h"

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
  // The bend of segment i is the angle of d = conj(rest_rel) * pose_rel with pose_rel =
  // conj(parent's rotation) * rotation. With M = parent's rotation * rest_rel (the parent's
  // frame carried to where segment i sits at rest), d = conj(M) * rotation, and
  // sin^2(angle / 2) = |vec(d)|^2 / |d|^2: precise for small bends (no acos of a cosine near
  // 1), monotonic in the angle (so the largest bend is the largest s2 and "at the limit" is
  // s2 >= sin^2(0.999 limit / 2)), and with no square root or acos per segment. The
  // quaternions are copied into blocks of separate x, y, z, w arrays first, so the
  // arithmetic runs in SIMD lanes.
  const size_t n = parent_.size();
  const double sl = limit_rad > 0.0 ? dm::sin(0.5 * 0.999 * limit_rad) : 2.0;
  const float s2_limit = static_cast<float>(sl * sl);
  struct Part {
    float max_s2 = -1.0f, max_n2 = 1.0f;  // the largest s2 / n2 so far
    size_t arg = 0;
    std::vector<size_t> by_level;
  };
  // Fixed blocks, independent of the thread count: the partial results are reduced in block
  // order, so ties and counts come out the same at any thread count.
  constexpr size_t kBlock = 4096, kLanes = 256;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<Part> parts(blocks);
  const Quat* rot = pose.rotation.data();
  parallel_for(blocks, threads, [&](size_t b0, size_t b1) {
    alignas(64) float mx[kLanes], my[kLanes], mz[kLanes], mw[kLanes], qx[kLanes], qy[kLanes], qz[kLanes], qw[kLanes],
        s2[kLanes], n2[kLanes];
    for (size_t b = b0; b < b1; ++b) {
      Part& p = parts[b];
      p.by_level.assign(levels_, 0);
      const size_t end = std::min(n, (b + 1) * kBlock);
      for (size_t c0 = b * kBlock; c0 < end; c0 += kLanes) {
        const size_t m = std::min(kLanes, end - c0);
        for (size_t k = 0; k < m; ++k) {
          const size_t i = c0 + k;
          const int32_t j = parent_[i];
          const Quat& r = rest_rel_[i];
          const Quat pr = j >= 0 ? rot[j] : Quat(1.0f, 0.0f, 0.0f, 0.0f);
          // M = pr * r
          mw[k] = pr.w * r.w - pr.x * r.x - pr.y * r.y - pr.z * r.z;
          mx[k] = pr.w * r.x + pr.x * r.w + pr.y * r.z - pr.z * r.y;
          my[k] = pr.w * r.y - pr.x * r.z + pr.y * r.w + pr.z * r.x;
          mz[k] = pr.w * r.z + pr.x * r.y - pr.y * r.x + pr.z * r.w;
          const Quat& q = rot[i];
          qx[k] = q.x, qy[k] = q.y, qz[k] = q.z, qw[k] = q.w;
        }
        for (size_t k = 0; k < m; ++k) {
          // d = conj(M) * q: w = M . q, vec = M.w q.v - q.w M.v - M.v x q.v
          const float w = mw[k] * qw[k] + mx[k] * qx[k] + my[k] * qy[k] + mz[k] * qz[k];
          const float vx = mw[k] * qx[k] - qw[k] * mx[k] - (my[k] * qz[k] - mz[k] * qy[k]);
          const float vy = mw[k] * qy[k] - qw[k] * my[k] - (mz[k] * qx[k] - mx[k] * qz[k]);
          const float vz = mw[k] * qz[k] - qw[k] * mz[k] - (mx[k] * qy[k] - my[k] * qx[k]);
          const float v2 = vx * vx + vy * vy + vz * vz;
          s2[k] = v2;
          n2[k] = v2 + w * w;
        }
        // s2 / n2 compared without a division: a / b > c / d <=> a d > c b (b, d > 0).
        for (size_t k = 0; k < m; ++k) {
          if (s2[k] * p.max_n2 > p.max_s2 * n2[k]) p.max_s2 = s2[k], p.max_n2 = n2[k], p.arg = c0 + k;
          if (s2[k] >= s2_limit * n2[k]) ++p.by_level[level_[c0 + k]];
        }
      }
    }
  });
  BendStats s;
  s.at_limit_by_level.assign(levels_, 0);
  double max_s2 = -1.0;
  for (const Part& p : parts) {
    const double r = p.max_s2 < 0.0f ? -1.0 : double(p.max_s2) / std::max(double(p.max_n2), 1e-30);
    if (r > max_s2) max_s2 = r, s.max_segment = p.arg;
    for (size_t l = 0; l < levels_; ++l) s.at_limit_by_level[l] += p.by_level[l];
  }
  for (size_t c : s.at_limit_by_level) s.at_limit += c;
  s.max_rad = n ? 2.0 * dm::asin(std::sqrt(std::clamp(max_s2, 0.0, 1.0))) : 0.0;
  return s;
}

}  // namespace treesway
