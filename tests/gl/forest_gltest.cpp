// Forests at scale (issue 14): per-instance frustum culling, levels of detail and impostors.
// A hand-built tree (tests/gl/test_tree.h) on a grid, so these check the renderer alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gl/test_tree.h"
#include "gl/gl_context.h"
#include "treesway/render/camera.h"
#include "treesway/render/egl_context.h"
#include "treesway/render/impostor.h"
#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"

using namespace treesway;

namespace {

render::EglContext& context() { return test::gl_context(); }

// Shortened under the sanitizer build (its runner sets TREESWAY_SANITIZED), where GL is ~10x slower.
bool short_run() { return std::getenv("TREESWAY_SANITIZED") != nullptr; }

render::RendererOptions options(int w, int h) {
  context().make_current();
  render::RendererOptions o;
  o.width = w;
  o.height = h;
  o.shadow_map_size = 512;
  o.texture_size = 64;
  o.impostor_size = 64;
  return o;
}

// side x side small trees `spacing` m apart, each turned, rest pose.
struct Grove {
  Tree tree = test::small_tree(12);
  render::Renderer renderer;
  Grove(int side, float spacing, int w, int h) : renderer(options(w, h)) {
    const size_t sp = renderer.add_species(tree, test::tube_mesh(tree.skeleton), test::leaf_quad());
    for (int i = 0; i < side * side; ++i) {
      const Vec3 at(spacing * float(i % side - side / 2), spacing * float(i / side - side / 2), 0.0f);
      renderer.add_tree(sp, glm::rotate(glm::translate(Mat4(1.0f), at), float(i) * 0.7f, kUp));
    }
  }
  Image draw(const render::Camera& c, const render::DrawOptions& d) {
    renderer.render(c, d);
    return renderer.read_pixels();
  }
};

size_t differing(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); i += 3)
    n += a.pixels[i] != b.pixels[i] || a.pixels[i + 1] != b.pixels[i + 1] || a.pixels[i + 2] != b.pixels[i + 2];
  return n;
}

render::Camera sweep_camera(int k, int n) {
  // Inside the grove at 1.6 m, turning a full circle while walking across it: trees in front,
  // beside and behind the eye, some cut by the frame's edges and the near plane.
  render::Camera c;
  const float a = 6.2831853f * float(k) / float(n);
  c.eye = Vec3(-9.0f + 18.0f * float(k) / float(n), -3.0f, 1.6f);
  c.target = c.eye + Vec3(std::cos(a), std::sin(a), 0.05f);
  c.fov_deg = 50.0f;
  c.near_m = 0.05f;
  c.far_m = 200.0f;
  return c;
}

}  // namespace

// The sweep draws every camera twice: culled, and with culling off (every tree submitted).
// The images must be the same bytes: no tree the camera sees, and no shadow that falls into
// view, may be dropped; and culling must have removed trees, or it tests nothing.
TEST(Forest, CullingSweepNeverDropsAVisibleTree) {
  Grove g(9, 2.5f, 96, 64);
  const int n = short_run() ? 6 : 16;
  size_t culled_frames = 0;
  for (int level : {0, -1}) {  // full detail everywhere, then levels by projected size
    for (int k = 0; k < n; ++k) {
      const render::Camera cam = sweep_camera(k, n);
      render::DrawOptions on, off;
      on.lod.pin = off.lod.pin = level;
      off.lod.cull = false;
      const Image all = g.draw(cam, off);
      ASSERT_EQ(g.renderer.stats().visible, 81u);
      const Image culled = g.draw(cam, on);
      const auto& s = g.renderer.stats();
      EXPECT_EQ(differing(all, culled), 0u) << "camera " << k << " (level " << level << "): " << s.visible << " trees in view, "
                                            << s.shadow_casters << " casters";
      EXPECT_GT(s.visible, 0u);
      culled_frames += s.visible < 81u;
      EXPECT_LE(s.visible, s.shadow_casters) << "every tree in view casts into the shadow map";
    }
  }
  EXPECT_GE(culled_frames, size_t(n)) << "the sweep should leave trees outside the view";
}

// Matrices are computed only for the trees drawn and only for what their level reads: an
// impostor needs one per card row, a full tree one per segment.
TEST(Forest, SkinningOnlyForDrawnTreesAndTheirLevel) {
  Grove g(9, 2.5f, 96, 64);
  render::DrawOptions d;
  d.shadows = false;
  d.lod.pin = 0;
  g.draw(sweep_camera(0, 16), d);
  const auto& s = g.renderer.stats();
  ASSERT_LT(s.visible, 81u);
  EXPECT_EQ(s.matrices, s.visible * g.tree.skeleton.size());
  d.lod.pin = 3;
  g.draw(sweep_camera(0, 16), d);
  EXPECT_EQ(g.renderer.stats().matrices, g.renderer.stats().visible * 9u);  // 8 rows: 9 row matrices
}

// Baked twice by two renderers: the same bytes; the views differ from each other and show
// the tree (some coverage, not all).
TEST(Forest, ImpostorAtlasIsDeterministic) {
  const Tree tree = test::small_tree(12);
  const render::RendererOptions o = options(16, 16);
  const render::ImpostorAtlas a = render::bake_impostor_atlas(tree, test::tube_mesh(tree.skeleton), test::leaf_quad(), {}, o);
  const render::ImpostorAtlas b = render::bake_impostor_atlas(tree, test::tube_mesh(tree.skeleton), test::leaf_quad(), {}, o);
  ASSERT_EQ(a.views, 8);
  ASSERT_EQ(a.color.width, a.views * a.cell_width);
  ASSERT_EQ(a.color.height, 64);
  EXPECT_EQ(a.color.pixels, b.color.pixels);
  EXPECT_EQ(a.normal.pixels, b.normal.pixels);
  EXPECT_EQ(a.depth.pixels, b.depth.pixels);
  size_t covered = 0, leafy = 0;
  for (size_t i = 3; i < a.color.pixels.size(); i += 4) {
    covered += a.color.pixels[i] == 255;
    leafy += a.color.pixels[i] == 255 && a.depth.pixels[i - 2] > 127;
  }
  const double total = double(a.color.pixels.size() / 4);
  EXPECT_GT(double(covered) / total, 0.03);
  EXPECT_LT(double(covered) / total, 0.8);
  EXPECT_GT(leafy, covered / 4) << "leaves are marked in the depth image's green";
  // View 0 (from +x) and view 2 (from +y) of this asymmetric tree differ.
  size_t diff = 0;
  for (int y = 0; y < a.cell_height; ++y)
    for (int x = 0; x < a.cell_width; ++x) diff += a.color.at(x, y)[3] != a.color.at(2 * a.cell_width + x, y)[3];
  EXPECT_GT(diff, size_t(a.cell_width));
}

// Two species whose impostor atlases differ (cell width, card half width, row heights) drawn
// side by side as impostors: each card must use its own atlas's values, so the picture is the
// same whichever species was added (and drawn) first. A per-atlas uniform set once, from the
// first species drawn, would stretch or squash the second one's card.
TEST(Forest, EachSpeciesImpostorUsesItsOwnAtlas) {
  const Tree narrow = test::small_tree(40);
  Tree wide = test::small_tree(40, 11);
  // The side branches twice as long and the trunk 1.5x as tall: a wider, taller card.
  Skeleton& s = wide.skeleton;
  for (size_t i = 0; i < s.size(); ++i) s.length[i] *= i < 4 ? 1.5f : 2.0f;
  for (size_t i = 1; i < s.size(); ++i)
    if (s.branch[i] == s.branch[size_t(s.parent[i])]) s.base[i] = s.tip(size_t(s.parent[i]));
  for (size_t b = 1; b < s.branches.size(); ++b) {
    const size_t first = size_t(s.branches[b].first_segment);
    s.base[first] = s.tip(size_t(s.parent[first])) - Vec3(0, 0, 0.2f);
    s.base[first + 1] = s.tip(first);
  }
  const render::Camera cam = [] {
    render::Camera c;
    c.eye = Vec3(0.0f, -30.0f, 3.0f);
    c.target = Vec3(0.0f, 0.0f, 3.0f);
    c.fov_deg = 20.0f;
    return c;
  }();
  render::DrawOptions d;
  d.lod.pin = int(render::DetailLevel::impostor);
  d.transparent = true;  // no sky, no ground: black where no tree is
  auto draw = [&](bool narrow_first, render::ImpostorAtlas* atlas_narrow, render::ImpostorAtlas* atlas_wide) {
    render::Renderer r(options(192, 96));
    const Tree& first = narrow_first ? narrow : wide;
    const Tree& second = narrow_first ? wide : narrow;
    const size_t a = r.add_species(first, test::tube_mesh(first.skeleton), test::leaf_quad());
    const size_t b = r.add_species(second, test::tube_mesh(second.skeleton), test::leaf_quad());
    const size_t sn = narrow_first ? a : b, sw = narrow_first ? b : a;
    // Trees added in the species' order, so the first species' cards are drawn first.
    r.add_tree(a, glm::translate(Mat4(1.0f), Vec3(narrow_first ? -5.0f : 5.0f, 0.0f, 0.0f)));
    r.add_tree(b, glm::translate(Mat4(1.0f), Vec3(narrow_first ? 5.0f : -5.0f, 0.0f, 0.0f)));
    r.render(cam, d);
    EXPECT_EQ(r.stats().per_level[size_t(render::DetailLevel::impostor)], 2u);
    if (atlas_narrow) *atlas_narrow = r.impostor_atlas(sn);
    if (atlas_wide) *atlas_wide = r.impostor_atlas(sw);
    return r.read_pixels();
  };
  render::ImpostorAtlas an, aw;
  const Image one = draw(true, &an, &aw);
  const Image other = draw(false, nullptr, nullptr);
  ASSERT_NE(an.cell_width, aw.cell_width) << "the two atlases must differ in layout for this test to tell";
  EXPECT_GT(aw.half_width_m, 1.5f * an.half_width_m);
  EXPECT_GT(aw.height_m, 1.2f * an.height_m);
  // Both trees show ...
  size_t shown = 0, left = 0;
  for (size_t i = 0; i < one.pixels.size(); i += 3)
    if (one.pixels[i] || one.pixels[i + 1] || one.pixels[i + 2]) {
      ++shown;
      left += (i / 3) % size_t(one.width) < size_t(one.width / 2);
    }
  EXPECT_GT(left, size_t(192 * 96 / 200));
  EXPECT_GT(shown - left, size_t(192 * 96 / 200));
  // ... and the same in both orders (the left half holds the narrow tree, the right the wide).
  const size_t diff = differing(one, other);
  std::printf("two species' impostors: %zu px of trees, %zu px differ between the orders\n", shown, diff);
  EXPECT_LE(diff, shown / 100) << "a species' impostor card depends on which species was drawn first";
}

// The same camera gives the same levels and pixels; far trees become impostors, near trees
// stay full, and trees in the band between are drawn at both.
TEST(Forest, LodChoiceIsDeterministic) {
  Grove g(9, 2.5f, 160, 90);
  render::Camera cam;
  cam.eye = Vec3(0.0f, -14.0f, 1.8f);
  cam.target = Vec3(0.0f, 0.0f, 1.8f);
  cam.fov_deg = 50.0f;
  render::DrawOptions d;
  d.lod.impostor_px = 40.0f;
  d.lod.lod2_px = d.lod.lod1_px = 200.0f;
  const Image a = g.draw(cam, d);
  const auto sa = g.renderer.stats();
  const Image b = g.draw(cam, d);
  const auto sb = g.renderer.stats();
  EXPECT_EQ(sa.per_level, sb.per_level);
  EXPECT_EQ(differing(a, b), 0u);
  EXPECT_GT(sa.per_level[0], 0u);
  EXPECT_GT(sa.per_level[3], 0u);
  EXPECT_GT(sa.per_level[0] + sa.per_level[3], sa.visible) << "some trees cross-fade";
  // No fade band: each tree at exactly one level.
  d.lod.fade = 0.0f;
  g.draw(cam, d);
  const auto& s = g.renderer.stats();
  EXPECT_EQ(s.per_level[0] + s.per_level[3], s.visible);
  // The cross-fade keeps the picture: full vs by-size differ only a little at this distance.
  render::DrawOptions full;
  full.lod.pin = 0;
  const Image f = g.draw(cam, full);
  EXPECT_LT(double(differing(f, a)) / double(160 * 90), 0.25);
}

// The far field costs cards, not meshes: 10,000 trees on a 100 x 100 grid, headless, small.
TEST(Forest, TenThousandTreesRenderHeadless) {
  const int side = short_run() ? 40 : 100;
  Grove g(side, 4.0f, 128, 72);
  render::Camera cam;
  cam.eye = Vec3(0.0f, -0.55f * 4.0f * float(side), 30.0f);
  cam.target = Vec3(0.0f, 0.0f, 0.0f);
  cam.fov_deg = 50.0f;
  cam.far_m = 2000.0f;
  const Image img = g.draw(cam, {});
  const auto& s = g.renderer.stats();
  EXPECT_EQ(s.trees, size_t(side * side));
  EXPECT_GT(s.visible, size_t(side * side / 3));
  EXPECT_GT(s.per_level[3], s.visible / 2);
  EXPECT_LE(s.draw_calls, 2u + 2u * 3u);  // sky, ground, 2 passes x (bark, leaves, impostor)
  render::DrawOptions bare;
  bare.bark = bare.leaves = false;
  const Image ground = g.draw(cam, bare);
  EXPECT_GT(double(differing(img, ground)) / double(128 * 72), 0.1) << "the trees cover part of the frame";
}

// The default camera (CameraParams{}: preset "auto") shows the trees of any forest: a 5 x 5
// grove 4 m apart, and a kilometre square of 40 x 40 trees scaled to 20 m, 25 m apart (as
// scenes/forest-10k.toml). Each is drawn with and without its trees; the trees must change a
// good share of the frame, and visibly (not a haze-coloured smudge). The front view from far
// enough to frame a kilometre square at eye height, with a fixed 250 m haze, showed ground,
// haze and sky alone (bench/results/render.md).
TEST(Forest, DefaultCameraShowsTheTreesOfAnyForest) {
  struct Case {
    int side;
    float spacing, scale;
    const char* what;
  };
  // The whole 1 km square even under the sanitizer: a sparser short run (20 x 20 trees 50 m
  // apart) showed trees in 0.36 % of the pixels, against the 1 % asked of a forest.
  for (const Case& c : {Case{5, 4.0f, 1.0f, "grove"}, Case{40, 25.0f, 5.0f, "1km"}}) {
    const int w = 320, h = 180;
    Grove g(1, 1.0f, w, h);
    g.renderer.clear();
    const size_t sp = g.renderer.add_species(g.tree, test::tube_mesh(g.tree.skeleton), test::leaf_quad());
    for (int i = 0; i < c.side * c.side; ++i) {
      const Vec3 at(c.spacing * (float(i % c.side) - 0.5f * float(c.side - 1)), c.spacing * (float(i / c.side) - 0.5f * float(c.side - 1)), 0.0f);
      g.renderer.add_tree(sp, glm::scale(glm::rotate(glm::translate(Mat4(1.0f), at), float(i) * 0.7f, kUp), Vec3(c.scale)));
    }
    const render::Camera cam = render::make_camera({}, g.renderer.bounds(), 0.0, float(w) / float(h));
    const Image img = g.draw(cam, {});
    EXPECT_EQ(g.renderer.stats().visible, size_t(c.side * c.side)) << c.what << ": the whole forest is framed";
    render::DrawOptions bare;
    bare.bark = bare.leaves = false;
    const Image ground = g.draw(cam, bare);
    size_t shown = 0;
    for (size_t i = 0; i < img.pixels.size(); i += 3) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d += std::abs(int(img.pixels[i + size_t(k)]) - int(ground.pixels[i + size_t(k)]));
      shown += d > 48;  // a tree pixel stands out from the ground behind it
    }
    const double share = double(shown) / double(w * h);
    if (const char* dir = std::getenv("TREESWAY_FOREST_OUT")) write_png(std::string(dir) + "/default_" + c.what + ".png", img);
    std::printf("[default camera] %s: %.2f %% of the pixels show a tree\n", c.what, 100.0 * share);
    EXPECT_GT(share, 0.01) << c.what << ": " << shown << " of " << w * h << " pixels show a tree (eye " << cam.eye.x << ", "
                           << cam.eye.y << ", " << cam.eye.z << "; haze " << g.renderer.fog_distance() << " m)";
  }
}

// A coarser mesh level (as tree/lod.h's LOD1: a thinner bark mesh, half the leaves) is drawn
// between full and impostor, reads fewer matrices, and culls like the others.
TEST(Forest, MeshLevelsAreDrawnBetweenFullAndImpostor) {
  Grove g(9, 2.5f, 160, 90);
  Leaves half;
  const Leaves& all = g.tree.leaves;
  for (size_t i = 0; i < all.count(); i += 2) {
    half.segment.push_back(all.segment[i]);
    half.position.push_back(all.position[i]);
    half.rotation.push_back(all.rotation[i]);
    half.size.push_back(all.size[i] * 1.4f);
    half.tint.push_back(all.tint[i]);
    half.phase.push_back(all.phase[i]);
  }
  Mesh bark = test::tube_mesh(g.tree.skeleton, 3);
  g.renderer.set_species_level(0, render::DetailLevel::lod1, bark, half, test::leaf_quad(), {});
  ASSERT_TRUE(g.renderer.has_level(0, render::DetailLevel::lod1));
  ASSERT_FALSE(g.renderer.has_level(0, render::DetailLevel::lod2));
  render::Camera cam;
  cam.eye = Vec3(0.0f, -14.0f, 1.8f);
  cam.target = Vec3(0.0f, 0.0f, 1.8f);
  cam.fov_deg = 50.0f;
  render::DrawOptions d;
  d.lod.lod1_px = 70.0f;
  d.lod.lod2_px = 50.0f;
  d.lod.impostor_px = 30.0f;
  const Image a = g.draw(cam, d);
  const auto s = g.renderer.stats();
  EXPECT_GT(s.per_level[0], 0u);
  EXPECT_GT(s.per_level[1], 0u);
  EXPECT_EQ(s.per_level[2], 0u) << "a level the species lacks is skipped";
  d.lod.cull = false;
  EXPECT_EQ(differing(a, g.draw(cam, d)), 0u);
  // Pinned to lod1: every tree in view reads the segments of its mesh only (here all of them:
  // the thin tube keeps every segment), and half the leaves are drawn.
  d.lod.cull = true;
  d.lod.pin = 1;
  d.shadows = false;
  g.draw(cam, d);
  EXPECT_EQ(g.renderer.stats().leaves, g.renderer.stats().visible * half.count());
}

// A template whose levels of detail fail to build (here a builder that throws as a GL or
// memory failure in the card bake would) is reported, naming the template, instead of leaving
// a forest silently at full detail: add_scene throws RuntimeError and leaves the renderer empty.
TEST(Forest, FailedLevelsOfDetailAreReportedWithTheTemplate) {
  context().make_current();
  SceneDesc desc = scene_from_preset("birch", 3);
  desc.trees.push_back(desc.trees[0]);
  desc.trees[1].position = Vec3(8.0f, 0.0f, 0.0f);
  const Scene scene(desc);
  render::Renderer r(options(64, 64));
  size_t calls = 0;
  const render::LodBuilder failing = [&](const Tree&, const Mesh&, const Mesh&) -> TreeLods {
    ++calls;
    throw RuntimeError("card bake: out of memory");
  };
  try {
    render::add_scene(r, scene, {}, true, failing);
    ADD_FAILURE() << "add_scene swallowed the failure";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\"birch\""), std::string::npos) << what;
    EXPECT_NE(what.find("seed 3"), std::string::npos) << what;
    EXPECT_NE(what.find("card bake: out of memory"), std::string::npos) << what;
  }
  EXPECT_EQ(calls, 1u) << "the two birches share one template";
  EXPECT_EQ(r.tree_count(), 0u);
  EXPECT_EQ(r.species_count(), 0u);
  // Without levels of detail the builder is not asked and the trees are added.
  render::add_scene(r, scene, {}, false, failing);
  EXPECT_EQ(calls, 1u);
  EXPECT_EQ(r.tree_count(), 2u);
  EXPECT_FALSE(r.has_level(0, render::DetailLevel::lod1));
}
