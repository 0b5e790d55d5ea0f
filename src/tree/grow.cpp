// Deterministic IFS iteration into a skeleton (T_depth, breadth first): the tree model built
// from the IFS maps (the tree module depends on ifs, never the other way).
#include <algorithm>
#include <cmath>

#include "ifs/levels.h"
#include "treesway/core/det_math.h"
#include "treesway/ifs/ifs.h"
#include "treesway/tree/skeleton.h"

namespace treesway::ifs {
namespace {

constexpr float kDeg = kPiF / 180.0f;

/// A branch waiting to be grown: the image of the base cylinder C under the composed maps,
/// kept as a frame (origin, orientation, length, base radius) so cylinders stay round.
struct PendingBranch {
  int32_t parent_segment = -1;
  int32_t parent_branch = -1;
  float attach = 0.0f;  // on the parent segment
  Vec3 origin{0.0f};
  Quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  float length = 1.0f;
  float radius = 0.1f;
  int group = -1;  // the map group that made it (-1: trunk or apex)
};

/// Turns q so that its axis moves toward `target` (unit) by `amount` radians, never past it.
/// Negative amounts turn away from target (toward -target). Gravitropism is this with
/// target +z, measured per metre of growth (so results do not depend on the segment count).
Quat bend_toward(const Quat& q, Vec3 target, float amount) {
  if (amount < 0.0f) {
    target = -target;
    amount = -amount;
  }
  const Vec3 axis = q * Vec3(0.0f, 0.0f, 1.0f);
  const Vec3 c = glm::cross(axis, target);
  const float s = glm::length(c);
  if (s < 1e-6f) return q;
  const float full = dm::atan2(s, glm::dot(axis, target));
  return glm::normalize(angle_axis(std::min(amount, full), c / s) * q);
}

}  // namespace

void grow_skeleton(const IfsParams& p, uint64_t seed, const Limits& limits, Skeleton& out) {
  validate(p);
  // The count is exact (random variation changes shapes, never counts), so the cap is
  // checked before a single array is allocated.
  const size_t total = segment_count(p);
  if (total > limits.max_segments)
    throw InputError("this tree would have " + std::to_string(total) + " segments, more than the limit of " +
                     std::to_string(limits.max_segments) +
                     " (raise it with --max-segments, or lower depth, nodes or segments in the tree file)");
  const std::vector<size_t> per_level = branch_counts(p);
  size_t total_branches = 0;
  for (size_t n : per_level) total_branches += n;

  out = Skeleton{};
  out.parent.reserve(total);
  out.branch.reserve(total);
  out.base.reserve(total);
  out.rotation.reserve(total);
  out.length.reserve(total);
  out.radius_base.reserve(total);
  out.radius_tip.reserve(total);
  out.branches.reserve(total_branches);

  Pcg32 trunk_rng(mix_seed(seed, 0xC0FFEEu));
  std::vector<PendingBranch> current(1), next;
  current[0].length = p.trunk.length * (1.0f + p.trunk.length_variation * trunk_rng.symmetric());
  current[0].radius = p.trunk.radius;
  std::vector<MapInstance> children;

  for (int level = 0; level <= p.depth && !current.empty(); ++level) {
    next.clear();
    const int s = segments_at_level(p, level);
    const float taper = lerp_level(p.trunk.taper, level, p.depth);
    const float shape = lerp_level(p.trunk.taper_shape, level, p.depth);
    const float level_gravi = lerp_level(p.trunk.gravitropism, level, p.depth) * kDeg;
    const float wobble = lerp_level(p.trunk.wobble_deg, level, p.depth) * kDeg;
    const float photo = p.trunk.phototropism * kDeg;
    const bool terminal = maps_at_level(p, level) == 0;
    for (const PendingBranch& pb : current) {
      const auto b = static_cast<int32_t>(out.branches.size());
      // One stream per branch, keyed by its breadth-first index: the tree depends only on
      // the seed, not on evaluation order.
      Pcg32 rng(mix_seed(seed, uint64_t(b)));
      Branch br;
      br.first_segment = static_cast<int32_t>(out.parent.size());
      br.segment_count = s;
      br.parent_segment = pb.parent_segment;
      br.parent_branch = pb.parent_branch;
      br.attach = pb.attach;
      br.level = static_cast<uint8_t>(level);
      br.terminal = terminal;
      out.branches.push_back(br);

      const bool own = pb.group >= 0 && p.maps[size_t(pb.group)].own_gravitropism;
      const float gravi = own ? p.maps[size_t(pb.group)].gravitropism * kDeg : level_gravi;
      const float seg_len = pb.length / float(s);
      Vec3 pos = pb.origin;
      Quat q = pb.rotation;
      for (int i = 0; i < s; ++i) {
        const float t0 = float(i) / float(s), t1 = float(i + 1) / float(s);
        out.parent.push_back(i == 0 ? pb.parent_segment : static_cast<int32_t>(out.parent.size()) - 1);
        out.branch.push_back(b);
        out.base.push_back(pos);
        out.rotation.push_back(q);
        out.length.push_back(seg_len);
        out.radius_base.push_back(std::max(p.trunk.min_radius, pb.radius * taper_at(taper, shape, t0)));
        out.radius_tip.push_back(std::max(p.trunk.min_radius, pb.radius * taper_at(taper, shape, t1)));
        pos += (q * Vec3(0.0f, 0.0f, 1.0f)) * seg_len;
        // Curvature for the next segment: gravitropism (toward / away from +z), phototropism
        // (outward, away from the trunk's axis), and a random wobble about an axis across
        // the segment. All three are per metre or per segment of growth along the branch.
        if (gravi != 0.0f) q = bend_toward(q, kUp, gravi * seg_len);
        if (photo != 0.0f) {
          const Vec3 out_dir(pos.x, pos.y, 0.0f);
          const float r = glm::length(out_dir);
          if (r > 1e-4f) q = bend_toward(q, out_dir / r, photo * seg_len);
        }
        if (wobble != 0.0f) {
          const float a = rng.uniform() * 2.0f * kPiF;
          q = glm::normalize(q * angle_axis(wobble * rng.symmetric(), Vec3(dm::cos(a), dm::sin(a), 0.0f)));
        }
      }
      if (terminal) continue;
      sample_children(p, level, rng, children);
      for (const MapInstance& c : children) {
        const float t = c.attach * float(s);
        const int seg = std::clamp(int(t), 0, s - 1);
        const auto ps = static_cast<size_t>(br.first_segment + seg);
        PendingBranch child;
        child.parent_segment = static_cast<int32_t>(ps);
        child.parent_branch = b;
        child.attach = std::clamp(t - float(seg), 0.0f, 1.0f);
        child.origin = out.base[ps] + out.axis(ps) * (child.attach * out.length[ps]);
        child.rotation = glm::normalize(out.rotation[ps] * c.rotation());
        child.length = pb.length * c.length_scale;
        const float r_attach = std::max(p.trunk.min_radius, pb.radius * taper_at(taper, shape, c.attach));
        child.radius = r_attach * c.radius_scale;
        child.group = c.group;
        next.push_back(child);
      }
    }
    std::swap(current, next);
  }
  TREESWAY_CHECK(out.parent.size() == total, "segment count formula disagrees with the iteration: " +
                                                 std::to_string(out.parent.size()) + " vs " + std::to_string(total));
}

}  // namespace treesway::ifs
