// Long runs (issue 7): an hour of simulated time at Beaufort 12 on every preset with no NaN,
// no infinity and no runaway energy, and a resident size that stays flat over a long run.
// Under sanitizers (TREESWAY_SANITIZED=1) the runs are cut to a minute or less: the sanitizer
// build looks for memory errors, the plain build for long-run stability.
//
// The hour runs with the leaves riding on their segments ([sim] leaf_dynamics = false): the
// leaves' flutter never feeds back on the branches (segment poses are bit-identical with and
// without it, tests/scene_test.cpp), and with full crowns (up to 200k leaves a tree) it would
// be most of the cost. The leaves' own 2-DOF flutter gets a run of its own, five minutes of the
// same storm, long against its periods (~0.1-1 s) and its damping time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"
#include "treesway/wind/wind_params.h"

namespace treesway {
namespace {

bool sanitized() { return std::getenv("TREESWAY_SANITIZED") != nullptr; }

long resident_kib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kib = 0;
      status >> kib;
      return kib;
    }
    status.ignore(1 << 20, '\n');
  }
  return -1;
}

// Largest distance of any segment tip from its rest position (m), and whether every value
// of the pose is finite.
struct PoseCheck {
  double max_offset = 0.0;
  bool finite = true;
};
PoseCheck check_pose(const Tree& tree, const Pose& pose) {
  PoseCheck c;
  const Skeleton& s = tree.skeleton;
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3 tip = pose.base[i] + pose.rotation[i] * Vec3(0, 0, s.length[i]);
    const Quat q = pose.rotation[i];
    if (!std::isfinite(tip.x) || !std::isfinite(tip.y) || !std::isfinite(tip.z) || !std::isfinite(q.w)) c.finite = false;
    c.max_offset = std::max(c.max_offset, static_cast<double>(glm::length(tip - s.tip(i))));
  }
  for (const Quat& q : pose.leaf_rotation)
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) c.finite = false;
  return c;
}

void soak_every_preset(double duration, bool leaf_dynamics) {
  const double dt = 1.0 / 15.0;  // the largest step the beam solver promises to be stable at
  // Every preset in one scene, 40 m apart, so the two threads step different trees at once.
  SceneDesc desc;
  std::vector<std::string> names;
  for (const PresetInfo& info : list_presets()) {
    SceneDesc one = scene_from_preset(info.name, 3);
    if (desc.trees.empty()) desc = one;
    else desc.trees.push_back(one.trees[0]);
    desc.trees.back().position = Vec3(40.0f * static_cast<float>(names.size()), 0.0f, 0.0f);
    names.push_back(info.name);
  }
  ASSERT_GE(names.size(), 6u);
  apply_beaufort(desc.wind, 12);
  desc.sim.leaf_dynamics = leaf_dynamics;
  Scene scene(desc);
  const size_t n = scene.tree_count();
  std::vector<double> height(n, 0.0), first_half_peak(n, 0.0), second_half_peak(n, 0.0);
  for (size_t t = 0; t < n; ++t)
    for (size_t i = 0; i < scene.tree(t).skeleton.size(); ++i)
      height[t] = std::max(height[t], double(scene.tree(t).skeleton.tip(i).z));
  const auto steps = static_cast<long>(duration / dt);
  for (long k = 0; k < steps; ++k) {
    scene.step(dt, 2);
    if (k % 15 != 0) continue;  // check once per simulated second
    for (size_t t = 0; t < n; ++t) {
      const PoseCheck c = check_pose(scene.tree(t), scene.pose(t));
      ASSERT_TRUE(c.finite) << names[t] << ": non-finite pose at t = " << scene.time() << " s";
      // Rotations keep lengths, so no point can leave a sphere of the tree's size; a runaway
      // would pin the tree at that bound.
      ASSERT_LT(c.max_offset, 2.0 * height[t]) << names[t] << " at t = " << scene.time() << " s";
      double& peak = k < steps / 2 ? first_half_peak[t] : second_half_peak[t];
      peak = std::max(peak, c.max_offset);
    }
  }
  for (size_t t = 0; t < n; ++t) {
    SCOPED_TRACE(names[t]);
    // Energy does not grow without bound: the second half's peak excursion is of the same
    // order as the first half's (a runaway grows it many times over).
    EXPECT_LT(second_half_peak[t], 2.0 * first_half_peak[t] + 0.05 * height[t]);
    EXPECT_GT(first_half_peak[t], 0.0) << "Beaufort 12 must move the tree";
  }
}

TEST(Soak, HourAtBeaufort12OnEveryPresetStaysFiniteAndBounded) {
  soak_every_preset(sanitized() ? 60.0 : 3600.0, /*leaf_dynamics=*/false);
}

TEST(Soak, LeafFlutterAtBeaufort12OnEveryPresetStaysFiniteAndBounded) {
  soak_every_preset(sanitized() ? 10.0 : 300.0, /*leaf_dynamics=*/true);
}

TEST(Soak, ResidentSizeStaysFlatOverALongRun) {
  SceneDesc desc = scene_from_preset("spruce", 1);
  apply_beaufort(desc.wind, 8);
  Scene scene(desc);
  for (int k = 0; k < 300; ++k) scene.step(1.0 / 30.0, 1);  // warm up: every buffer allocated
  const long before = resident_kib();
  const int steps = sanitized() ? 1500 : 15000;
  for (int k = 0; k < steps; ++k) scene.step(1.0 / 30.0, 1);
  const long after = resident_kib();
  ASSERT_GT(before, 0);
  // No per-step allocation that is kept: growth below 1 MiB over thousands of steps.
  EXPECT_LT(after - before, 1024) << "resident size grew from " << before << " KiB to " << after << " KiB";
}

}  // namespace
}  // namespace treesway
