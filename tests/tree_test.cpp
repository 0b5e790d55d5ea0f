// Trees: presets, determinism, skeleton order, leaves, tree files and their bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "treesway/tree/mesh.h"
#include "treesway/tree/stats.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

template <class T, class A>
bool same_bytes(const std::vector<T, A>& a, const std::vector<T, A>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_tree(const Tree& a, const Tree& b) {
  const Skeleton &x = a.skeleton, &y = b.skeleton;
  return same_bytes(x.parent, y.parent) && same_bytes(x.branch, y.branch) && same_bytes(x.base, y.base) &&
         same_bytes(x.rotation, y.rotation) && same_bytes(x.length, y.length) &&
         same_bytes(x.radius_base, y.radius_base) && same_bytes(x.radius_tip, y.radius_tip) &&
         same_bytes(a.leaves.segment, b.leaves.segment) && same_bytes(a.leaves.position, b.leaves.position) &&
         same_bytes(a.leaves.rotation, b.leaves.rotation) && same_bytes(a.leaves.size, b.leaves.size) &&
         same_bytes(a.leaves.tint, b.leaves.tint) && same_bytes(a.leaves.phase, b.leaves.phase);
}

std::string error_of(const std::string& text) {
  try {
    const TreeParams p = parse_tree_params(text, "bad.toml");
    Limits lim;
    lim.max_segments = 100000;
    (void)generate_tree(p, 1, lim);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* const kPresets[] = {"spruce", "pine", "oak", "maple", "birch", "willow"};

}  // namespace

TEST(Presets, AllSixAreListedWithDescriptions) {
  const auto list = list_presets();
  for (const char* name : kPresets) {
    bool found = false;
    for (const auto& p : list)
      if (p.name == name) {
        found = true;
        EXPECT_FALSE(p.description.empty()) << name;
        EXPECT_FALSE(p.path.empty()) << name;
      }
    EXPECT_TRUE(found) << name;
  }
}

TEST(Presets, EveryPresetGeneratesAModerateTree) {
  for (const auto& info : list_presets()) {
    const TreeParams p = load_preset(info.name);
    EXPECT_EQ(p.name, info.name);
    const Tree t = generate_tree(p, 1);
    EXPECT_GT(t.skeleton.size(), 500u) << info.name;
    EXPECT_LT(t.skeleton.size(), 20000u) << info.name;  // real time rendering and CI stay fast
    EXPECT_GT(t.leaves.count(), 1000u) << info.name;
    EXPECT_LT(t.leaves.count(), 400000u) << info.name;  // a tenth of the default --max-leaves
  }
}

TEST(Presets, RealSizes) {
  // Height, DBH (m) and crown width ranges of real trees of the species (e.g. Forestry
  // Commission / Roloff, "Bäume Mitteleuropas"); the presets must fall inside.
  struct Expect {
    const char* name;
    float h_lo, h_hi, dbh_lo, dbh_hi, crown_lo, crown_hi;
  };
  const Expect expect[] = {
      {"spruce", 20, 32, 0.35f, 0.65f, 4, 10}, {"pine", 15, 30, 0.3f, 0.6f, 4, 11},
      {"oak", 15, 30, 0.7f, 1.5f, 10, 25},     {"maple", 12, 25, 0.4f, 0.8f, 8, 18},
      {"birch", 15, 25, 0.2f, 0.45f, 5, 12},   {"willow", 9, 20, 0.5f, 1.0f, 8, 18},
  };
  for (const Expect& e : expect)
    for (uint64_t seed : {1u, 2u}) {
      const TreeParams p = load_preset(e.name);
      const TreeStats s = tree_stats(generate_tree(p, seed), p.leaves.crossed);
      EXPECT_GE(s.height_m, e.h_lo) << e.name;
      EXPECT_LE(s.height_m, e.h_hi) << e.name;
      EXPECT_GE(s.dbh_m, e.dbh_lo) << e.name;
      EXPECT_LE(s.dbh_m, e.dbh_hi) << e.name;
      EXPECT_GE(s.crown_width_m, e.crown_lo) << e.name;
      EXPECT_LE(s.crown_width_m, e.crown_hi) << e.name;
    }
}

TEST(Presets, PatternsAreTheDocumentedOnes) {
  EXPECT_EQ(load_preset("spruce").ifs.pattern, ifs::Pattern::monopodial);
  EXPECT_EQ(load_preset("pine").ifs.pattern, ifs::Pattern::monopodial);
  EXPECT_EQ(load_preset("oak").ifs.pattern, ifs::Pattern::sympodial);
  EXPECT_EQ(load_preset("maple").ifs.pattern, ifs::Pattern::dichotomous);
}

TEST(Presets, EmbeddedTextEqualsTheShippedFile) {
  // The library embeds presets/*.toml at build time; the file users copy must be the same tree.
  for (const char* name : kPresets) {
    const std::string path = std::string(TREESWAY_SOURCE_DIR) + "/presets/" + name + ".toml";
    const Tree a = generate_tree(load_tree_file(path), 3), b = generate_tree(load_preset(name), 3);
    EXPECT_TRUE(same_tree(a, b)) << name;
  }
}

TEST(Presets, DoNotDependOnTheWorkingDirectory) {
  const auto old = std::filesystem::current_path();
  std::filesystem::current_path(std::filesystem::temp_directory_path());
  EXPECT_NO_THROW((void)load_preset("oak"));
  std::filesystem::current_path(old);
}

TEST(Presets, UnknownNameListsTheKnownOnes) {
  try {
    (void)load_preset("baobab");
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("baobab"), std::string::npos);
    EXPECT_NE(msg.find("spruce"), std::string::npos) << msg;
  }
}

TEST(Determinism, SameSeedSameBytesOtherSeedOtherTree) {
  for (const char* name : {"spruce", "oak", "maple"}) {
    const TreeParams p = load_preset(name);
    const Tree a = generate_tree(p, 42), b = generate_tree(p, 42), c = generate_tree(p, 43);
    EXPECT_TRUE(same_tree(a, b)) << name;
    EXPECT_FALSE(same_tree(a, c)) << name;
    EXPECT_EQ(a.seed, 42u);
  }
}

TEST(Determinism, SameTreeAndLeafMeshAtAnyThreadCount) {
  // Leaf placement and the leaf mesh run in parallel by blocks of branches / leaves; each
  // branch draws from its own streams and writes its own slots, so the count of threads must
  // not show in a single bit. 3 threads on 2 cores also gives blocks that run one after another.
  for (const char* name : {"oak", "willow", "spruce"}) {
    const TreeParams p = load_preset(name);
    const Tree one = generate_tree(p, 9, {}, 1);
    const Mesh model = build_leaf_model(p.leaves.aspect, p.leaves.crossed);
    std::vector<uint32_t> owner_one;
    const Mesh mesh_one = build_leaf_mesh(one, model, &owner_one, 1);
    for (int threads : {2, 3, 0}) {
      const Tree t = generate_tree(p, 9, {}, threads);
      EXPECT_TRUE(same_tree(one, t)) << name << " at " << threads << " threads";
      std::vector<uint32_t> owner;
      const Mesh mesh = build_leaf_mesh(t, model, &owner, threads);
      ASSERT_EQ(mesh.vertices.size(), mesh_one.vertices.size()) << name;
      EXPECT_EQ(0, std::memcmp(mesh.vertices.data(), mesh_one.vertices.data(), mesh.vertices.size() * sizeof(MeshVertex)))
          << name << " at " << threads << " threads";
      EXPECT_EQ(mesh.indices, mesh_one.indices) << name;
      EXPECT_EQ(owner, owner_one) << name;
    }
  }
}

TEST(Skeleton, ParentsBeforeChildrenAndContiguousBranches) {
  for (const char* name : kPresets) {
    const Tree t = generate_tree(load_preset(name), 5);
    const Skeleton& s = t.skeleton;
    ASSERT_EQ(s.parent[0], -1);
    for (size_t i = 1; i < s.size(); ++i) {
      ASSERT_GE(s.parent[i], 0) << name << " " << i;
      ASSERT_LT(s.parent[i], static_cast<int32_t>(i)) << name << " " << i;
    }
    int32_t next = 0;
    uint8_t last_level = 0;
    for (size_t b = 0; b < s.branches.size(); ++b) {
      const Branch& br = s.branches[b];
      ASSERT_EQ(br.first_segment, next) << name;  // contiguous, in branch order
      ASSERT_GE(br.level, last_level) << name;    // breadth first
      last_level = br.level;
      next += br.segment_count;
      for (int k = 0; k < br.segment_count; ++k) ASSERT_EQ(s.branch[size_t(br.first_segment + k)], int32_t(b));
      if (b == 0) continue;
      ASSERT_LT(br.parent_branch, int32_t(b));
      ASSERT_EQ(s.branch[size_t(br.parent_segment)], br.parent_branch);
      ASSERT_EQ(s.parent[size_t(br.first_segment)], br.parent_segment);
      // The child starts on its parent's axis, at `attach` along the parent segment: inside it.
      const auto ps = size_t(br.parent_segment);
      const Vec3 on_axis = s.base[ps] + s.axis(ps) * (br.attach * s.length[ps]);
      ASSERT_LT(glm::length(s.base[size_t(br.first_segment)] - on_axis), 1e-4f) << name;
      ASSERT_LE(s.radius_base[size_t(br.first_segment)], s.radius_base[ps] + 1e-6f) << name;
    }
    ASSERT_EQ(size_t(next), s.size());
    // Segments within a branch are joined end to end.
    for (size_t i = 1; i < s.size(); ++i)
      if (s.branch[i] == s.branch[size_t(s.parent[i])]) {
        ASSERT_LT(glm::length(s.base[i] - s.tip(size_t(s.parent[i]))), 1e-3f) << name << " " << i;
      }
    for (size_t i = 0; i < s.size(); ++i) {
      ASSERT_GT(s.length[i], 0.0f);
      ASSERT_GT(s.radius_tip[i], 0.0f);
      ASSERT_NEAR(glm::length(s.rotation[i]), 1.0f, 1e-4f);
    }
  }
}

// Leaves grow on the leaf-bearing wood: terminal branches (from leaves.start) and every
// segment no thicker than leaves.max_radius (radii before the pipe model thickens them);
// short-shoot leaves sit within a shoot's length of their segment.
TEST(Leaves, OnlyOnLeafBearingWood) {
  for (const char* name : kPresets) {
    TreeParams p = load_preset(name);
    p.leaves.pipe_ratio = 0.0f;  // keep the radii the bearing rule saw
    const Tree t = generate_tree(p, 9);
    const Skeleton& s = t.skeleton;
    std::vector<bool> has_child(s.branches.size(), false);
    for (size_t b = 1; b < s.branches.size(); ++b) has_child[size_t(s.branches[b].parent_branch)] = true;
    for (size_t b = 0; b < s.branches.size(); ++b) ASSERT_EQ(s.branches[b].terminal, !has_child[b]) << name;
    const float reach = p.shoots.spacing > 0.0f ? p.shoots.length * (1.0f + p.shoots.length_variation) : 0.0f;
    size_t on_inner = 0;
    for (size_t i = 0; i < t.leaves.count(); ++i) {
      const int32_t seg = t.leaves.segment[i];
      ASSERT_GE(seg, 0);
      ASSERT_LT(size_t(seg), s.size());
      const bool terminal = s.branches[size_t(s.branch[size_t(seg)])].terminal;
      const float r = 0.5f * (s.radius_base[size_t(seg)] + s.radius_tip[size_t(seg)]);
      ASSERT_TRUE(terminal || r <= p.leaves.max_radius) << name << " leaf " << i << " on a segment of radius " << r;
      on_inner += terminal ? 0 : 1;
      ASSERT_GT(t.leaves.size[i], 0.0f);
      ASSERT_GE(t.leaves.tint[i], -1.0f);
      ASSERT_LE(t.leaves.tint[i], 1.0f);
      ASSERT_GE(t.leaves.phase[i], 0.0f);
      ASSERT_LT(t.leaves.phase[i], 1.0f);
      ASSERT_NEAR(glm::length(t.leaves.rotation[i]), 1.0f, 1e-4f);
      ASSERT_LE(t.leaves.position[i].z, s.length[size_t(seg)] + reach + 1e-4f);
    }
    // Every preset carries leaves inside the crown too, not only on its outermost twigs.
    EXPECT_GT(on_inner, t.leaves.count() / 20) << name;
  }
}

TEST(Leaves, TerminalOnlyWithoutMaxRadiusAndShoots) {
  TreeParams p = load_preset("oak");
  p.leaves.max_radius = 0.0f;
  p.shoots.spacing = 0.0f;
  const Tree t = generate_tree(p, 2);
  ASSERT_GT(t.leaves.count(), 0u);
  for (size_t i = 0; i < t.leaves.count(); ++i)
    ASSERT_TRUE(t.skeleton.branches[size_t(t.skeleton.branch[size_t(t.leaves.segment[i])])].terminal);
}

// One short shoot per `spacing` metres of leaf-bearing wood, `leaves` leaves on each, each
// leaf within the shoot's reach of its segment's axis.
TEST(Shoots, CountFollowsSpacingAndLeavesSitOnTheShoot) {
  TreeParams p = load_preset("birch");
  p.leaves.density = 0.0f;
  p.leaves.pipe_ratio = 0.0f;
  p.shoots.spacing = 0.1f;
  p.shoots.leaves = 3;
  p.shoots.length = 0.2f;
  p.shoots.length_variation = 0.0f;
  const Tree t = generate_tree(p, 4);
  const Skeleton& s = t.skeleton;
  double bearing = 0.0;
  for (const Branch& b : s.branches)
    for (int i = 0; i < b.segment_count; ++i) {
      const auto k = size_t(b.first_segment + i);
      const float r = 0.5f * (s.radius_base[k] + s.radius_tip[k]);
      if (r <= p.leaves.max_radius) bearing += s.length[k];
      else if (b.terminal) bearing += s.length[k] * std::clamp(1.0f - (p.leaves.start * float(b.segment_count) - float(i)), 0.0f, 1.0f);
    }
  const double shoots = double(t.leaves.count()) / 3.0;
  EXPECT_EQ(t.leaves.count() % 3, 0u);
  EXPECT_NEAR(shoots, bearing / 0.1, 0.03 * bearing / 0.1);
  for (size_t i = 0; i < t.leaves.count(); ++i) {
    const Vec3 q = t.leaves.position[i];
    const size_t k = size_t(t.leaves.segment[i]);
    const float axis_dist = std::sqrt(q.x * q.x + q.y * q.y);
    ASSERT_LE(axis_dist, std::max(s.radius_base[k], s.radius_tip[k]) + 0.2f + 1e-4f);
    ASSERT_GE(q.z, -0.2f - 1e-4f);
    ASSERT_LE(q.z, s.length[k] + 0.2f + 1e-4f);
  }
}

// The pipe model: every segment's base cross-section carries the leaf area beyond it at
// leaves.pipe_ratio (m^2 of leaf per cm^2 of wood), or more.
TEST(Leaves, PipeModelThickensTwigsToCarryTheirLeaves) {
  TreeParams p = load_preset("oak");
  const Tree t = generate_tree(p, 3);
  p.leaves.pipe_ratio = 0.0f;
  const Tree bare = generate_tree(p, 3);
  const Skeleton& s = t.skeleton;
  ASSERT_EQ(t.leaves.count(), bare.leaves.count());
  std::vector<double> area(s.size(), 0.0);
  for (size_t i = 0; i < t.leaves.count(); ++i)
    area[size_t(t.leaves.segment[i])] += 0.25 * kPi * 0.5 * double(t.leaves.size[i]) * t.leaves.size[i];
  for (size_t k = s.size(); k-- > 0;)
    if (s.parent[k] >= 0) area[size_t(s.parent[k])] += area[k];
  size_t thickened = 0;
  const double ratio = double(load_preset("oak").leaves.pipe_ratio);
  for (size_t k = 0; k < s.size(); ++k) {
    const double need = std::sqrt(area[k] / (ratio * 1e4 * kPi));
    ASSERT_GE(double(s.radius_base[k]), need * (1.0 - 1e-4)) << "segment " << k;
    ASSERT_GE(s.radius_base[k], bare.skeleton.radius_base[k]);
    thickened += s.radius_base[k] > bare.skeleton.radius_base[k] ? 1 : 0;
  }
  EXPECT_GT(thickened, s.size() / 10);
  EXPECT_FLOAT_EQ(s.radius_base[0], bare.skeleton.radius_base[0]);  // the trunk is thicker than the pipes
}

TEST(Leaves, CountPerBranchOrDensity) {
  TreeParams p = load_preset("birch");
  p.leaves.max_radius = 0.0f;  // the terminal branches only, no short shoots
  p.shoots.spacing = 0.0f;
  p.leaves.count = 7;
  const Tree t = generate_tree(p, 1);
  size_t terminal = 0;
  for (const Branch& b : t.skeleton.branches) terminal += b.terminal ? 1 : 0;
  EXPECT_EQ(t.leaves.count(), terminal * 7);
  p.leaves.count = 0;
  p.leaves.density = 10.0f;
  p.leaves.start = 0.0f;
  const Tree d = generate_tree(p, 1);
  double length = 0.0;
  for (const Branch& b : d.skeleton.branches)
    if (b.terminal)
      for (int i = 0; i < b.segment_count; ++i) length += d.skeleton.length[size_t(b.first_segment + i)];
  EXPECT_NEAR(double(d.leaves.count()), 10.0 * length, 0.03 * 10.0 * length);
}

TEST(Leaves, LimitIsChecked) {
  const TreeParams p = load_preset("spruce");
  Limits lim;
  lim.max_leaves = 100;
  try {
    (void)generate_tree(p, 1, lim);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-leaves"), std::string::npos);
  }
}

TEST(TreeFile, DefaultsAndEveryTable) {
  const TreeParams p = parse_tree_params(
      "name = \"x\"\ndescription = \"d\"\npattern = \"sympodial\"\ndepth = 2\n"
      "[trunk]\nlength = 4\nradius = 0.1\nsegments = [5, 2]\n"
      "[apex]\nangle = 30\n"
      "[[maps]]\nname = \"m\"\nnodes = 2\nper_node = 2\nlevels = [0, 1]\n"
      "[leaves]\ncount = 3\ncrossed = true\n"
      "[wood]\nyoungs_modulus = 7e9\n",
      "x.toml");
  EXPECT_EQ(p.name, "x");
  EXPECT_EQ(p.ifs.pattern, ifs::Pattern::sympodial);
  EXPECT_EQ(p.ifs.trunk.length, 4.0f);
  EXPECT_EQ(p.ifs.trunk.segments, Vec2(5.0f, 2.0f));
  EXPECT_EQ(p.ifs.apex.angle_deg, 30.0f);
  ASSERT_EQ(p.ifs.maps.size(), 1u);
  EXPECT_EQ(p.ifs.maps[0].map_count(), 4);
  EXPECT_EQ(p.ifs.maps[0].level_max, 1);
  EXPECT_EQ(p.leaves.count, 3);
  EXPECT_TRUE(p.leaves.crossed);
  EXPECT_EQ(p.wood.youngs_modulus, 7e9);
  EXPECT_EQ(p.wood.density, WoodParams{}.density);  // unset keys keep their defaults
  const Tree t = generate_tree(p, 1);
  EXPECT_EQ(t.skeleton.size(), ifs::segment_count(p.ifs));
}

TEST(TreeFile, MapGroupGravitropismBendsOnlyItsBranches) {
  const TreeParams p = parse_tree_params(
      "depth = 1\n[trunk]\nlength = 10\nsegments = [4, 10]\nwobble = 0\n"
      "[[maps]]\nname = \"level\"\nattach = 0.5\nangle = 90\n"
      "[[maps]]\nname = \"weeping\"\nattach = 0.6\nangle = 90\ngravitropism = -60\n",
      "g.toml");
  EXPECT_FALSE(p.ifs.maps[0].own_gravitropism);
  EXPECT_TRUE(p.ifs.maps[1].own_gravitropism);
  const Tree t = generate_tree(p, 1);
  const Skeleton& s = t.skeleton;
  ASSERT_EQ(s.branches.size(), 3u);
  auto last_axis = [&](size_t b) {
    const Branch& br = s.branches[b];
    return s.axis(size_t(br.first_segment + br.segment_count - 1));
  };
  EXPECT_NEAR(last_axis(1).z, 0.0f, 1e-5f);  // straight out, no gravitropism by default
  EXPECT_LT(last_axis(2).z, -0.9f);          // 5 m at -60 deg/m: hanging straight down
}

TEST(TreeFile, UnknownKeyNamesFileLineAndKey) {
  const std::string msg = error_of("name = \"x\"\n[trunk]\nlength = 3\nlenght = 4\n");
  EXPECT_NE(msg.find("bad.toml:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("trunk.lenght"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  EXPECT_NE(error_of("colour = 3\n").find("bad.toml:1"), std::string::npos);
  EXPECT_NE(error_of("[[maps]]\nname = \"a\"\nangel = 3\n").find("maps[0].angel"), std::string::npos);
}

TEST(TreeFile, WrongTypeAndOutOfRange) {
  std::string msg = error_of("depth = \"three\"\n");
  EXPECT_NE(msg.find("bad.toml:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected an integer"), std::string::npos) << msg;
  msg = error_of("[trunk]\nlength = -2\n");
  EXPECT_NE(msg.find("bad.toml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("trunk.length"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  msg = error_of("pattern = \"fractal\"\n");
  EXPECT_NE(msg.find("monopodial"), std::string::npos) << msg;
  msg = error_of("[trunk]\nsegments = 2.5\n");
  EXPECT_NE(msg.find("whole number"), std::string::npos) << msg;
  msg = error_of("[[maps]]\nlevels = [2, 1]\n");
  EXPECT_NE(msg.find("maps[0].levels"), std::string::npos) << msg;
  msg = error_of("[leaves]\ncrossed = 1\n");
  EXPECT_NE(msg.find("true or false"), std::string::npos) << msg;
  msg = error_of("depth = 9\n");
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  msg = error_of("[trunk\n");
  EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
}

TEST(TreeFile, SegmentLimit) {
  const std::string msg = error_of("depth = 6\n[[maps]]\nnodes = 20\n");
  EXPECT_NE(msg.find("--max-segments"), std::string::npos) << msg;
}

TEST(TreeFile, MissingFile) {
  try {
    (void)load_tree_file("/nonexistent/tree.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/tree.toml"), std::string::npos);
  }
}

TEST(TreeParamsFromCode, AreValidated) {
  TreeParams p = load_preset("oak");
  p.ifs.trunk.length = -1.0f;
  EXPECT_THROW((void)generate_tree(p, 1), InputError);
  p = load_preset("oak");
  p.leaves.size = 0.0f;
  EXPECT_THROW((void)generate_tree(p, 1), InputError);
  p = load_preset("oak");
  p.ifs.maps[0].length_scale = Vec2(1.5f);
  EXPECT_THROW((void)generate_tree(p, 1), InputError);
}

// Leaf area, crown projection and crown LAI of every preset in the ranges of real trees
// (docs/tree-format.md "Foliage of the presets", with their sources), counting each blade's
// real outline: broadleaves a crown LAI of 3 to 6; conifers, whose cards are needle-shoot
// silhouettes, a silhouette LAI of 2.5 to 8.
TEST(Stats, PresetFoliageInItsDocumentedRange) {
  struct Expect {
    const char* name;
    double area_lo, area_hi, lai_lo, lai_hi;
  };
  const Expect expect[] = {
      {"oak", 500, 1500, 3, 6},   {"maple", 500, 1500, 3, 6},     {"birch", 150, 600, 3, 6},
      {"willow", 150, 600, 3, 6}, {"spruce", 150, 800, 2.5, 8},   {"pine", 150, 800, 2.5, 8},
  };
  for (const Expect& e : expect) {
    const TreeParams p = load_preset(e.name);
    const FoliageStats f = foliage_stats(generate_tree(p, 1), p);
    std::printf("[tree] %-7s leaf area %.0f m^2, crown projection %.0f m^2, crown LAI %.2f\n", e.name, f.leaf_area_m2,
                f.crown_projected_area_m2, f.crown_lai);
    EXPECT_GE(f.leaf_area_m2, e.area_lo) << e.name;
    EXPECT_LE(f.leaf_area_m2, e.area_hi) << e.name;
    EXPECT_GE(f.crown_lai, e.lai_lo) << e.name;
    EXPECT_LE(f.crown_lai, e.lai_hi) << e.name;
  }
}

// The solvers' leaf area (Leaves::blade_area, set by generate_tree from the species' outline)
// is the leaf area `info` reports, not the ellipse the solvers used before.
TEST(Stats, SolversBladeAreaIsTheReportedLeafArea) {
  for (const char* name : {"oak", "willow", "spruce"}) {
    const TreeParams p = load_preset(name);
    const Tree t = generate_tree(p, 1);
    double sum = 0.0, ellipse = 0.0;
    for (size_t i = 0; i < t.leaves.count(); ++i) {
      sum += t.leaves.blade_area(i);
      ellipse += 0.25 * kPi * 0.5 * double(t.leaves.size[i]) * t.leaves.size[i];
    }
    EXPECT_EQ(t.leaves.blade_aspect, p.leaves.aspect) << name;
    EXPECT_NEAR(sum, foliage_stats(t, p).leaf_area_m2, 1e-6 * sum) << name;
    EXPECT_LT(sum, 0.7 * ellipse) << name;  // the outlines cover far less than the ellipse
  }
}

// Foliage figures of a hand-made tree: four leaves at the corners of a 2 m square.
TEST(Stats, FoliageAreaAndConvexHullOfASquare) {
  Tree t;
  Skeleton& s = t.skeleton;
  s.resize(1);
  s.parent[0] = -1;
  s.branch[0] = 0;
  s.base[0] = Vec3(0.0f);
  s.rotation[0] = Quat(1.0f, 0.0f, 0.0f, 0.0f);
  s.length[0] = 1.0f;
  s.radius_base[0] = s.radius_tip[0] = 0.1f;
  s.branches.push_back(Branch{0, 1, -1, -1, 0.0f, 0, true});
  t.leaves.resize(4);
  const Vec3 corners[] = {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  for (size_t i = 0; i < 4; ++i) {
    t.leaves.segment[i] = 0;
    t.leaves.position[i] = corners[i];
    t.leaves.rotation[i] = glm::angleAxis(float(kPi / 2.0), Vec3(1.0f, 0.0f, 0.0f));  // blade along +z: no reach in x, y
    t.leaves.size[i] = 0.1f;
    t.leaves.tint[i] = 0.0f;
    t.leaves.phase[i] = 0.0f;
  }
  const FoliageStats f = foliage_stats(t, 0.5f, 0.4f);
  EXPECT_NEAR(f.leaf_area_m2, 4.0 * 0.4 * 0.5 * 0.01, 1e-7);  // the outline's share of each 10 x 5 cm card
  EXPECT_NEAR(f.crown_projected_area_m2, 4.0, 1e-5);
  EXPECT_NEAR(f.crown_lai, f.leaf_area_m2 / 4.0, 1e-9);
}

TEST(TreeFile, ShootsAndFoliageKeysAreRangeChecked) {
  const TreeParams p = parse_tree_params(
      "[leaves]\nmax_radius = 0.01\npipe_ratio = 0.3\n[shoots]\nspacing = 0.2\nlength = 0.1\nleaves = 4\n"
      "gravitropism = -30\nleaf_spread = 40\n",
      "s.toml");
  EXPECT_FLOAT_EQ(p.leaves.max_radius, 0.01f);
  EXPECT_FLOAT_EQ(p.leaves.pipe_ratio, 0.3f);
  EXPECT_FLOAT_EQ(p.shoots.spacing, 0.2f);
  EXPECT_EQ(p.shoots.leaves, 4);
  EXPECT_FLOAT_EQ(p.shoots.gravitropism_deg, -30.0f);
  for (const char* bad : {"[shoots]\nleaves = 0\n", "[shoots]\nspacing = -1\n", "[leaves]\nmax_radius = 2\n",
                          "[shoots]\nlenght = 0.1\n"}) {
    try {
      (void)parse_tree_params(bad, "bad.toml");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.toml:2"), std::string::npos) << e.what();
    }
  }
}

TEST(Stats, BreastHeightDiameterOfAStraightTrunk) {
  TreeParams p;
  p.ifs.depth = 0;
  p.ifs.trunk.length = 10.0f;
  p.ifs.trunk.radius = 0.2f;
  p.ifs.trunk.taper = Vec2(0.5f);
  p.ifs.trunk.segments = Vec2(7.0f);
  p.leaves.count = 0;
  p.leaves.density = 0.0f;
  const Tree t = generate_tree(p, 1);
  // r(z) = 0.2 (1 - 0.5 z / 10): at 1.3 m, 2 r = 0.4 (1 - 0.065) = 0.374
  EXPECT_NEAR(trunk_diameter_at(t.skeleton, 1.3f), 0.374f, 1e-4f);
  const TreeStats s = tree_stats(t, false);
  EXPECT_NEAR(s.height_m, 10.0f, 1e-4f);
  EXPECT_NEAR(s.total_branch_length_m, 10.0f, 1e-4f);
  EXPECT_EQ(s.leaves, 0u);
}
