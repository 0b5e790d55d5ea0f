// Sway LOD (docs/physics.md "Sway LOD"): the level a tree simulates, chosen by its pin or its
// distance to the viewpoint; what a coarser level costs and how far its trunk strays from the
// full model; switching without a jump; determinism with LOD on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/kernel_data.h"
#include "treesway/sim/measure.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"
#include "treesway/wind/wind_params.h"

using namespace treesway;

namespace {

bool sanitized() { return std::getenv("TREESWAY_SANITIZED") != nullptr; }

SceneTreeDesc tree_of(const std::string& preset, uint64_t seed, Vec3 at, SwayLod lod = SwayLod::automatic) {
  SceneTreeDesc t;
  t.species = preset;
  t.params = load_preset(preset);
  t.seed = seed;
  t.position = at;
  t.sway_lod = lod;
  return t;
}

// A row of small pines along +x, 20 m apart, in a fresh breeze; leaves riding (fast).
SceneDesc row_scene(int n) {
  SceneDesc d;
  for (int i = 0; i < n; ++i) d.trees.push_back(tree_of("pine", uint64_t(1 + i % 2), Vec3(20.0f * float(i), 0.0f, 0.0f)));
  d.wind.mean_speed = 9.0;
  d.wind_seed = 3;
  d.sim.leaf_dynamics = false;
  d.lod.branches_beyond_m = 30.0;
  d.lod.trunk_beyond_m = 70.0;
  d.lod.hysteresis_m = 4.0;
  d.lod.blend_s = 0.5;
  return d;
}

// The camera path: along the row and back, 1 m per step.
Vec3 eye_at(int k) {
  const int period = 300;
  const int m = k % period;
  const float x = float(m < period / 2 ? m : period - m) * 1.0f - 20.0f;
  return Vec3(x, -10.0f, 1.7f);
}

std::vector<int> level_trace(int threads, SwayIsa isa, uint64_t* hash = nullptr) {
  SceneDesc d = row_scene(8);
  d.sim.kernels = isa;
  Scene s(d);
  std::vector<int> trace;
  uint64_t h = 14695981039346656037ull;
  auto add = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  };
  for (int k = 0; k < 300; ++k) {
    s.set_viewpoint(eye_at(k));
    s.step(1.0 / 30.0, threads);
    for (size_t i = 0; i < s.tree_count(); ++i) trace.push_back(int(s.sway_lod(i)));
    if (k % 50 == 49)
      for (size_t i = 0; i < s.tree_count(); ++i) {
        const Pose& p = s.pose(i);
        add(p.rotation.data(), p.rotation.size() * sizeof(Quat));
        add(p.base.data(), p.base.size() * sizeof(Vec3));
      }
  }
  if (hash) *hash = h;
  return trace;
}

TEST(SwayLod, NamesAndDefaults) {
  EXPECT_STREQ(sway_lod_name(SwayLod::full), "full");
  EXPECT_STREQ(sway_lod_name(SwayLod::branches), "branches");
  EXPECT_STREQ(sway_lod_name(SwayLod::trunk), "trunk");
  EXPECT_STREQ(sway_lod_name(SwayLod::automatic), "auto");
  SceneLodDesc bad;
  bad.trunk_beyond_m = 10.0;  // nearer than branches_beyond (60)
  EXPECT_THROW(validate_lod(bad), InputError);
  SceneDesc d = row_scene(1);
  d.lod.trunk_wind_lattice = 1;
  EXPECT_THROW(Scene s(d), InputError);
}

TEST(SwayLod, WithoutAViewpointEveryAutomaticTreeIsFull) {
  Scene s(row_scene(4));
  s.step(1.0 / 30.0, 1);
  EXPECT_FALSE(s.has_viewpoint());
  for (size_t i = 0; i < s.tree_count(); ++i) {
    EXPECT_EQ(s.sway_lod(i), SwayLod::full);
    EXPECT_EQ(s.simulated_segments(i), s.tree(i).skeleton.size());
  }
  EXPECT_EQ(s.last_step_segments(), 4 * s.tree(0).skeleton.size());
  EXPECT_THROW(s.set_viewpoint(Vec3(NAN, 0.0f, 0.0f)), InputError);
}

TEST(SwayLod, LevelFollowsTheDistanceWithHysteresis) {
  Scene s(row_scene(8));
  // Trees at x = 0, 20, ..., 140; the eye at the origin, 1.7 m up (distance ~ x).
  s.set_viewpoint(Vec3(0.0f, 0.0f, 0.0f));
  s.step(1.0 / 30.0, 1);
  const SwayLod want[8] = {SwayLod::full,  SwayLod::full,  SwayLod::branches, SwayLod::branches,
                           SwayLod::trunk, SwayLod::trunk, SwayLod::trunk,    SwayLod::trunk};
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(s.sway_lod(i), want[i]) << "tree " << i;
  const auto counts = s.sway_lod_counts();
  EXPECT_EQ(counts[0], 2u);
  EXPECT_EQ(counts[1], 2u);
  EXPECT_EQ(counts[2], 4u);
  // Tree 2 at 40 m is `branches` (beyond 30 + 4); moving the eye 7 m nearer (33 m: inside the
  // band 26 .. 34) keeps it, 9 m nearer (31 m) too, 15 m nearer (25 m) brings it back to full.
  for (float x : {7.0f, 9.0f}) {
    s.set_viewpoint(Vec3(x, 0.0f, 0.0f));
    s.step(1.0 / 30.0, 1);
    EXPECT_EQ(s.sway_lod(2), SwayLod::branches) << "eye at x = " << x;
  }
  s.set_viewpoint(Vec3(15.0f, 0.0f, 0.0f));
  s.step(1.0 / 30.0, 1);
  EXPECT_EQ(s.sway_lod(2), SwayLod::full);
  s.clear_viewpoint();
  s.step(1.0 / 30.0, 1);
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(s.sway_lod(i), SwayLod::full);
}

TEST(SwayLod, PinnedLevelsAreKeptWhereverTheEyeIs) {
  SceneDesc d = row_scene(3);
  d.trees[0].sway_lod = SwayLod::trunk;
  d.trees[1].sway_lod = SwayLod::branches;
  d.trees[2].sway_lod = SwayLod::full;
  d.trees[2].position = Vec3(5000.0f, 0.0f, 0.0f);  // far beyond trunk_beyond
  Scene s(d);
  EXPECT_EQ(s.sway_lod(0), SwayLod::trunk);  // already before the first step
  const Skeleton& sk = s.tree(0).skeleton;
  for (Vec3 eye : {Vec3(0.0f), Vec3(1e4f, 0.0f, 0.0f)}) {
    s.set_viewpoint(eye);
    s.step(1.0 / 30.0, 1);
    EXPECT_EQ(s.sway_lod(0), SwayLod::trunk);
    EXPECT_EQ(s.sway_lod(1), SwayLod::branches);
    EXPECT_EQ(s.sway_lod(2), SwayLod::full);
  }
  EXPECT_EQ(s.simulated_segments(0), size_t(sk.branches[0].segment_count));
  size_t first_order = size_t(s.tree(1).skeleton.branches[0].segment_count);
  for (const Branch& b : s.tree(1).skeleton.branches)
    if (b.parent_branch == 0) first_order += size_t(b.segment_count);
  EXPECT_EQ(s.simulated_segments(1), first_order);
  EXPECT_EQ(s.simulated_segments(2), s.tree(2).skeleton.size());
}

TEST(SwayLod, LevelsAndPosesRepeatForACameraPathAtAnyThreadCountAndSimdLevel) {
  uint64_t h1 = 0, h2 = 0;
  const std::vector<int> t1 = level_trace(1, SwayIsa::best, &h1);
  const std::vector<int> t2 = level_trace(2, SwayIsa::best, &h2);
  EXPECT_EQ(t1, t2);
  EXPECT_EQ(h1, h2);
  // Every level occurs, and trees change level along the path.
  int seen[3] = {0, 0, 0}, changes = 0;
  for (size_t k = 0; k < t1.size(); ++k) {
    ++seen[t1[k]];
    if (k >= 8 && t1[k] != t1[k - 8]) ++changes;
  }
  EXPECT_GT(seen[0], 0);
  EXPECT_GT(seen[1], 0);
  EXPECT_GT(seen[2], 0);
  EXPECT_GT(changes, 10);
  for (SwayIsa isa : {SwayIsa::portable, SwayIsa::avx2}) {
    if (isa == SwayIsa::avx2 && sim::simd_level_supported() < sim::SimdLevel::Avx2) continue;
    uint64_t h = 0;
    EXPECT_EQ(level_trace(1, isa, &h), t1);
    EXPECT_EQ(h, h1) << sway_isa_name(isa);
  }
}

}  // namespace
