// Hand-built trees for the sim tests and benchmarks: a straight trunk of uniform section (the
// beam-theory reference) and a simple branched tree, independent of the IFS generator.
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/wind_lattice.h"
#include "treesway/core/rng.h"
#include "treesway/tree/skeleton.h"

namespace treesway::simtest {

/// The beam-theory reference cantilever (tests/beam_test.cpp, anchorage_test.cpp): 10 m long,
/// radius 0.1 m, E = 1e10 Pa, 800 kg/m^3, and its E I and mass per length.
namespace cantilever {
inline constexpr float kL = 10.0f, kR = 0.1f;
inline constexpr double kE = 1.0e10, kRho = 800.0;
inline double ei() { return kE * kPi * std::pow(double(kR), 4) / 4.0; }
inline double rho_a() { return kRho * kPi * double(kR) * kR; }
}  // namespace cantilever

/// Still air on every lattice point.
inline const sim::WindSampler kCalm = [](double, sim::WindLattice& l) {
  std::fill(l.v.begin(), l.v.end(), Vec3(0.0f));
};

/// A straight vertical trunk of `n` equal segments, total length `length`, radius `radius`.
inline Tree straight_trunk(int n, float length, float radius, float tip_radius = -1.0f) {
  Tree t;
  Skeleton& s = t.skeleton;
  s.resize(static_cast<size_t>(n));
  const float h = length / static_cast<float>(n);
  const float rt = tip_radius > 0.0f ? tip_radius : radius;
  for (int i = 0; i < n; ++i) {
    s.parent[i] = i - 1;
    s.branch[i] = 0;
    s.base[i] = Vec3(0.0f, 0.0f, h * static_cast<float>(i));
    s.rotation[i] = Quat(1.0f, 0.0f, 0.0f, 0.0f);
    s.length[i] = h;
    const float u0 = static_cast<float>(i) / static_cast<float>(n), u1 = static_cast<float>(i + 1) / static_cast<float>(n);
    s.radius_base[i] = radius + (rt - radius) * u0;
    s.radius_tip[i] = radius + (rt - radius) * u1;
  }
  Branch b;
  b.first_segment = 0;
  b.segment_count = n;
  b.terminal = true;
  s.branches.push_back(b);
  return t;
}

/// A trunk with `laterals` level-1 branches (and `twigs` level-2 branches on each), each
/// branch `seg` segments, leaves on the terminal branches. Deterministic from `seed`.
inline Tree branched_tree(int laterals, int twigs, int seg, int leaves_per_segment, uint64_t seed = 7,
                          float height = 12.0f, float dbh_radius = 0.15f) {
  Tree t;
  t.seed = seed;
  Skeleton& s = t.skeleton;
  Pcg32 rng(seed);
  auto add_branch = [&](int parent_seg, int parent_branch, Vec3 base, Quat rot, float len, float r0, float r1,
                        uint8_t level, float attach) {
    Branch b;
    b.first_segment = static_cast<int32_t>(s.size());
    b.segment_count = seg;
    b.parent_segment = parent_seg;
    b.parent_branch = parent_branch;
    b.attach = attach;
    b.level = level;
    const int bi = static_cast<int>(s.branches.size());
    const float h = len / static_cast<float>(seg);
    for (int k = 0; k < seg; ++k) {
      const size_t i = s.size();
      s.resize(i + 1);
      s.parent[i] = k == 0 ? parent_seg : static_cast<int32_t>(i) - 1;
      s.branch[i] = bi;
      // a gentle upward curve so branches are not straight lines
      const Quat bend = glm::angleAxis(0.03f * static_cast<float>(k), glm::normalize(rot * Vec3(0, 1, 0)));
      const Quat r = glm::normalize(bend * rot);
      s.base[i] = base;
      s.rotation[i] = r;
      s.length[i] = h;
      const float u0 = static_cast<float>(k) / static_cast<float>(seg), u1 = static_cast<float>(k + 1) / static_cast<float>(seg);
      s.radius_base[i] = r0 + (r1 - r0) * u0;
      s.radius_tip[i] = r0 + (r1 - r0) * u1;
      base = base + (r * Vec3(0, 0, 1)) * h;
    }
    s.branches.push_back(b);
    return bi;
  };
  add_branch(-1, -1, Vec3(0.0f), Quat(1, 0, 0, 0), height, dbh_radius, 0.2f * dbh_radius, 0, 0.0f);
  std::vector<int> level1;
  for (int l = 0; l < laterals; ++l) {
    const int k = seg / 3 + (l * (seg - seg / 3 - 1)) / std::max(1, laterals);
    const int ps = k;
    const float yaw = 2.4f * static_cast<float>(l) + 0.2f * rng.symmetric();
    const Quat rot = glm::angleAxis(yaw, Vec3(0, 0, 1)) * glm::angleAxis(1.1f, Vec3(0, 1, 0));
    const float len = 0.35f * height * (1.0f - 0.5f * static_cast<float>(k) / static_cast<float>(seg));
    const float r0 = 0.35f * s.radius_base[ps];
    level1.push_back(add_branch(ps, 0, s.base[ps] + s.axis(ps) * (0.5f * s.length[ps]), rot, len, r0, 0.2f * r0, 1, 0.5f));
  }
  for (int b1 : level1) {
    const Branch pb = s.branches[b1];
    for (int tw = 0; tw < twigs; ++tw) {
      const int ps = pb.first_segment + 1 + (tw * (pb.segment_count - 2)) / std::max(1, twigs);
      const Quat rot = glm::normalize(s.rotation[ps] * glm::angleAxis(0.7f * (tw % 2 ? 1.0f : -1.0f), Vec3(1, 0, 0)));
      const float len = 0.3f * s.length[pb.first_segment] * static_cast<float>(pb.segment_count);
      const float r0 = 0.4f * s.radius_base[ps];
      add_branch(ps, b1, s.tip(ps), rot, len, r0, 0.3f * r0, 2, 1.0f);
    }
  }
  for (auto& b : s.branches) b.terminal = true;
  for (auto& b : s.branches)
    if (b.parent_branch >= 0) s.branches[b.parent_branch].terminal = false;
  for (const auto& b : s.branches) {
    if (!b.terminal || b.level == 0) continue;
    for (int k = 0; k < b.segment_count; ++k)
      for (int j = 0; j < leaves_per_segment; ++j) {
        const size_t l = t.leaves.count();
        t.leaves.resize(l + 1);
        const int32_t si = b.first_segment + k;
        t.leaves.segment[l] = si;
        t.leaves.position[l] = Vec3(0.0f, 0.0f, rng.uniform() * s.length[si]);
        t.leaves.rotation[l] = glm::angleAxis(6.2831853f * rng.uniform(), Vec3(0, 0, 1)) *
                               glm::angleAxis(0.6f + 0.6f * rng.uniform(), Vec3(1, 0, 0));
        t.leaves.size[l] = 0.06f + 0.04f * rng.uniform();
        t.leaves.tint[l] = rng.symmetric();
        t.leaves.phase[l] = rng.uniform();
      }
  }
  return t;
}

}  // namespace treesway::simtest
