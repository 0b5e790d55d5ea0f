// generate_tree: the IFS skeleton, then leaves on the terminal branches.
#include <algorithm>
#include <cmath>

#include "treesway/core/det_math.h"
#include "treesway/core/rng.h"
#include "treesway/tree/tree_params.h"

namespace treesway {
namespace {

void validate_leaves(const LeafParams& l) {
  const SourceLocation none;
  require_range(l.count, 0, 10000, "leaves.count");
  require_range(l.density, 0.0, 10000.0, "leaves.density", none, "1/m");
  require_range(l.start, 0.0, 1.0, "leaves.start");
  require_range(l.size, 0.001, 2.0, "leaves.size", none, "m");
  require_range(l.size_variation, 0.0, 0.9, "leaves.size_variation");
  require_range(l.aspect, 0.01, 4.0, "leaves.aspect");
  require_range(l.angle_deg, 0.0, 180.0, "leaves.angle", none, "deg");
  require_range(l.angle_variation_deg, 0.0, 90.0, "leaves.angle_variation", none, "deg");
  require_range(l.phyllotaxis_deg, -360.0, 360.0, "leaves.phyllotaxis", none, "deg");
  require_range(l.twist_variation_deg, 0.0, 180.0, "leaves.twist_variation", none, "deg");
  require_range(l.tint_variation, 0.0, 1.0, "leaves.tint_variation");
}

constexpr uint64_t kLeafCountSalt = 0x1EAFC0u, kLeafPlaceSalt = 0x1EAF91u;

/// Leaves along each terminal branch, spaced evenly from `start` to the tip with jitter,
/// turning by the phyllotaxis angle from one to the next (Prusinkiewicz & Lindenmayer,
/// "The Algorithmic Beauty of Plants", 1990, ch. 4: the divergence angle of spiral
/// phyllotaxis; 137.5 deg is the golden angle). Each leaf is the shared model of skeleton.h
/// turned so its blade leaves the branch at `angle` from the axis, outward, and scaled.
void grow_leaves(const LeafParams& l, uint64_t seed, const Limits& limits, Tree& tree) {
  const Skeleton& sk = tree.skeleton;
  std::vector<uint32_t> per_branch(sk.branches.size(), 0);
  size_t total = 0;
  for (size_t b = 0; b < sk.branches.size(); ++b) {
    const Branch& br = sk.branches[b];
    if (!br.terminal) continue;
    if (l.count > 0) {
      per_branch[b] = uint32_t(l.count);
    } else {
      float len = 0.0f;
      for (int i = 0; i < br.segment_count; ++i) len += sk.length[size_t(br.first_segment + i)];
      // Random rounding keeps the expected count exact for short twigs (density * length < 1).
      Pcg32 rng(mix_seed(seed ^ kLeafCountSalt, b));
      const float want = l.density * len * (1.0f - l.start);
      per_branch[b] = uint32_t(std::floor(want + rng.uniform()));
    }
    total += per_branch[b];
  }
  if (total > limits.max_leaves)
    throw InputError("this tree would have " + std::to_string(total) + " leaves, more than the limit of " +
                     std::to_string(limits.max_leaves) +
                     " (raise it with --max-leaves, or lower leaves.count / leaves.density in the tree file)");
  Leaves& lv = tree.leaves;
  lv.resize(total);
  constexpr float kDeg = kPiF / 180.0f;
  size_t n = 0;
  for (size_t b = 0; b < sk.branches.size(); ++b) {
    const uint32_t count = per_branch[b];
    if (count == 0) continue;
    const Branch& br = sk.branches[b];
    Pcg32 rng(mix_seed(seed ^ kLeafPlaceSalt, b));
    float azimuth = rng.uniform() * 2.0f * kPiF;
    for (uint32_t k = 0; k < count; ++k, ++n) {
      const float jitter = 0.4f * rng.symmetric();
      const float t = std::clamp(l.start + (1.0f - l.start) * (float(k) + 0.5f + jitter) / float(count), 0.0f, 1.0f);
      const float ts = t * float(br.segment_count);
      const int seg = std::clamp(int(ts), 0, br.segment_count - 1);
      const auto s = size_t(br.first_segment + seg);
      const float f = std::clamp(ts - float(seg), 0.0f, 1.0f);
      const float r = sk.radius_base[s] + (sk.radius_tip[s] - sk.radius_base[s]) * f;
      azimuth += l.phyllotaxis_deg * kDeg;
      const Vec3 radial(dm::cos(azimuth), dm::sin(azimuth), 0.0f);
      const Vec3 tangent(-radial.y, radial.x, 0.0f);
      const float alpha = std::clamp(l.angle_deg + l.angle_variation_deg * rng.symmetric(), 0.0f, 180.0f) * kDeg;
      const Vec3 blade = dm::sin(alpha) * radial + dm::cos(alpha) * Vec3(0.0f, 0.0f, 1.0f);
      // Leaf frame columns: width (x) along the tangent, blade (y), face normal (z) = x cross y.
      const Mat3 m(tangent, blade, glm::cross(tangent, blade));
      const Quat twist = angle_axis(l.twist_variation_deg * kDeg * rng.symmetric(), Vec3(0.0f, 1.0f, 0.0f));
      lv.segment[n] = int32_t(s);
      lv.position[n] = r * radial + Vec3(0.0f, 0.0f, f * sk.length[s]);
      lv.rotation[n] = glm::normalize(glm::quat_cast(m) * twist);
      lv.size[n] = l.size * (1.0f + l.size_variation * rng.symmetric());
      lv.tint[n] = l.tint_variation * rng.symmetric();
      lv.phase[n] = rng.uniform();
    }
  }
}

}  // namespace

Tree generate_tree(const TreeParams& params, uint64_t seed, const Limits& limits) {
  validate_leaves(params.leaves);
  Tree tree;
  tree.seed = seed;
  ifs::grow_skeleton(params.ifs, seed, limits, tree.skeleton);
  grow_leaves(params.leaves, seed, limits, tree);
  return tree;
}

}  // namespace treesway
