// Renderer tests on a headless EGL context (Mesa's llvmpipe in CI, a GPU where there is one).
// They use a hand-built tree (tests/gl/test_tree.h) so they check the renderer alone, and
// compare images with stated tolerances, never exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gl/test_tree.h"
#include "gl/gl_context.h"
#include "treesway/core/error.h"
#include "treesway/io/textures.h"
#include "treesway/render/egl_context.h"
#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"

using namespace treesway;

namespace {

render::EglContext& context() { return test::gl_context(); }

struct Rig {
  Tree tree = test::small_tree();
  render::Renderer renderer;
  explicit Rig(int size = 192, int msaa = 4)
      : renderer([&] {
          context().make_current();
          render::RendererOptions o;
          o.width = o.height = size;
          o.msaa_samples = msaa;
          o.shadow_map_size = 1024;
          return o;
        }()) {
    const size_t sp = renderer.add_species(tree, test::tube_mesh(tree.skeleton), test::leaf_quad());
    renderer.add_tree(sp, Mat4(1.0f));
  }
  Image draw(const render::Camera& cam, const render::DrawOptions& d = {}) {
    renderer.render(cam, d);
    return renderer.read_pixels();
  }
  render::Camera camera(const std::string& preset = "front") {
    render::CameraParams p;
    p.preset = preset;
    return render::make_camera(p, renderer.bounds(), 0.0, 1.0f);
  }
};

float luminance(const uint8_t* p) { return 0.2126f * float(p[0]) + 0.7152f * float(p[1]) + 0.0722f * float(p[2]); }

// Pixels whose largest channel difference exceeds `tol` (0..255).
double differing_fraction(const Image& a, const Image& b, int tol) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const uint8_t *p = a.at(x, y), *q = b.at(x, y);
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(q[c])));
      n += d > tol;
    }
  return double(n) / (double(a.width) * a.height);
}

// Leaf-coloured: clearly green, brighter in green than in red and blue.
size_t green_pixels(const Image& img) {
  size_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.at(x, y);
      n += p[1] > p[0] + 8 && p[1] > p[2] + 8;
    }
  return n;
}

}  // namespace

// The context itself (version, profile, clear and draw read back): gl/context_gltest.cpp.

TEST(Render, FrameIsNotEmptyAndShowsTheTree) {
  Rig rig;
  const auto cam = rig.camera();
  const Image full = rig.draw(cam);
  render::DrawOptions no_tree;
  no_tree.bark = no_tree.leaves = false;
  const Image empty = rig.draw(cam, no_tree);
  // The tree covers a good part of the picture: at least 3 % of the pixels change.
  EXPECT_GT(differing_fraction(full, empty, 12), 0.03);
  // And the picture is not one flat colour.
  float lo = 255, hi = 0;
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x) lo = std::min(lo, luminance(full.at(x, y))), hi = std::max(hi, luminance(full.at(x, y)));
  EXPECT_GT(hi - lo, 60.0f);
}

TEST(Render, LeavesArePresentAsLeafColouredPixels) {
  Rig rig;
  const auto cam = rig.camera("close");
  render::DrawOptions d;
  d.ground = false;  // the grass is green too; the sky is blue
  const Image with = rig.draw(cam, d);
  d.leaves = false;
  const Image without = rig.draw(cam, d);
  EXPECT_LT(green_pixels(without), 20u);
  EXPECT_GT(green_pixels(with), size_t(0.01 * with.width * with.height));
}

TEST(Render, AlphaTestCutsTheLeafOutline) {
  // A fully opaque leaf texture covers more pixels than the procedural outline does.
  context().make_current();
  Tree t = test::small_tree();
  auto draw_with = [&](std::optional<Image> tex) {
    render::RendererOptions o;
    o.width = o.height = 160;
    o.leaf_texture = std::move(tex);
    render::Renderer r(o);
    r.add_species(t, test::tube_mesh(t.skeleton), test::leaf_quad());
    r.add_tree(0, Mat4(1.0f));
    render::CameraParams p;
    p.preset = "close";
    render::DrawOptions d;
    d.ground = false;
    r.render(render::make_camera(p, r.bounds(), 0.0, 1.0f), d);
    return green_pixels(r.read_pixels());
  };
  Image opaque(16, 16, 4);
  for (size_t i = 0; i < opaque.pixels.size(); i += 4) opaque.pixels[i + 1] = 160, opaque.pixels[i + 3] = 255;
  const size_t cut = draw_with(std::nullopt), full = draw_with(opaque);
  EXPECT_GT(full, cut + cut / 10);
}

TEST(Render, PoseMovesPixelsAndTheRestPoseRepeatsExactly) {
  Rig rig;
  const auto cam = rig.camera();
  const Image a = rig.draw(cam);
  const Image b = rig.draw(cam);
  EXPECT_EQ(a.pixels, b.pixels) << "the same pose must give the same frame";
  rig.renderer.set_pose(0, test::bent_pose(rig.tree, 0.08f));
  const Image c = rig.draw(cam);
  EXPECT_GT(differing_fraction(a, c, 24), 0.005);
  rig.renderer.set_pose(0, Pose::rest(rig.tree));
  const Image d = rig.draw(cam);
  EXPECT_EQ(a.pixels, d.pixels);
}

TEST(Render, SkinningBlendsParentAndSegmentAtJoints) {
  // Bending only the top segment must leave the bottom of the trunk where it was.
  Rig rig(160, 1);
  const auto cam = rig.camera("side");
  render::DrawOptions d;
  d.leaves = false;
  d.shadows = false;  // the bent top's shadow would move on the ground below
  const Image a = rig.draw(cam, d);
  Pose p = Pose::rest(rig.tree);
  p.rotation[3] = glm::angleAxis(0.6f, Vec3(1, 0, 0)) * p.rotation[3];
  rig.renderer.set_pose(0, p);
  const Image b = rig.draw(cam, d);
  const int h = a.height;
  // Rows below the middle of the picture (the lower trunk and ground) stay the same ...
  size_t changed_low = 0, changed_high = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool diff = std::abs(int(a.at(x, y)[0]) - int(b.at(x, y)[0])) > 24;
      (y > h * 2 / 3 ? changed_low : changed_high) += diff;
    }
  EXPECT_EQ(changed_low, 0u);
  EXPECT_GT(changed_high, 20u);
}

TEST(Render, ShadowDarkensTheGroundUnderTheTree) {
  Rig rig(192);
  auto& L = rig.renderer.lighting();
  L.sun_elevation_deg = 70.0f;
  render::Camera cam;
  cam.eye = Vec3(0.0f, -0.5f, 14.0f);  // looking down at the foot of the tree
  cam.target = Vec3(0.0f, 0.0f, 0.0f);
  cam.fov_deg = 40.0f;
  render::DrawOptions opts;
  const Image lit = rig.draw(cam, opts);
  opts.shadows = false;
  const Image unlit = rig.draw(cam, opts);
  opts.bark = opts.leaves = false;
  const Image bare = rig.draw(cam, opts);  // ground only: tells ground pixels from tree pixels
  // Compare the ground around where the sun's shadow of the crown falls.
  const Vec3 sun = L.sun_direction();
  const Vec3 crown(0.0f, 0.0f, 3.3f);
  const Vec3 shadow_pt = crown - sun * (crown.z / sun.z);
  const Mat4 vp = cam.projection(1.0f) * cam.view();
  const Vec4 clip = vp * Vec4(shadow_pt, 1.0f);
  const int sx = int((clip.x / clip.w * 0.5f + 0.5f) * float(lit.width)), sy = int((0.5f - 0.5f * clip.y / clip.w) * float(lit.height));
  ASSERT_GT(sx, 10);
  ASSERT_LT(sx, lit.width - 10);
  ASSERT_GT(sy, 10);
  ASSERT_LT(sy, lit.height - 10);
  double sum_lit = 0, sum_unlit = 0;
  int ground_pixels = 0;
  for (int y = sy - 8; y <= sy + 8; ++y)
    for (int x = sx - 8; x <= sx + 8; ++x) {
      if (std::abs(luminance(bare.at(x, y)) - luminance(unlit.at(x, y))) > 2.0f) continue;  // a tree pixel
      ++ground_pixels;
      sum_lit += luminance(lit.at(x, y));
      sum_unlit += luminance(unlit.at(x, y));
    }
  ASSERT_GT(ground_pixels, 100) << "the shadow region should show ground";
  EXPECT_LT(sum_lit, 0.85 * sum_unlit) << "shadow at pixel " << sx << "," << sy;
}

TEST(Render, ForestOfManyTreesIsAFewDrawCallsPerSpecies) {
  Rig rig(128);
  for (int i = 1; i < 200; ++i)
    rig.renderer.add_tree(0, glm::translate(Mat4(1.0f), Vec3(float(i % 20) * 3.0f, float(i / 20) * 3.0f, 0.0f)));
  render::DrawOptions full;
  full.lod.pin = 0;  // every tree at full detail (by projected size most would be impostors here)
  const Image img = rig.draw(rig.camera(), full);
  const auto& s = rig.renderer.stats();
  EXPECT_EQ(s.trees, 200u);
  EXPECT_EQ(s.visible, 200u);
  // sky + ground + (bark + leaves) colour + (bark + leaves) shadow: 6, independent of tree count.
  EXPECT_EQ(s.draw_calls, 6u);
  EXPECT_EQ(s.leaves, 200u * rig.tree.leaves.count());
  EXPECT_EQ(s.per_level[0], 200u);
  // By projected size: full, impostor and trees fading between them; still at most sky + ground
  // + 2 passes x (bark + leaves + impostor) for the one species.
  rig.draw(rig.camera());
  const auto& a = rig.renderer.stats();
  EXPECT_LE(a.draw_calls, 8u);
  EXPECT_GT(a.per_level[3], 0u);
  EXPECT_GE(a.per_level[0] + a.per_level[3], 200u);
}

// Golden image: 256 x 256, a fixed tree, pose and camera. Tolerance: a pixel differs when a
// channel is off by more than 24 of 255; at most 1 % of the pixels may differ (rasterisers
// differ in edge coverage and filtering, not in the picture). Regenerate after an intended
// change with TREESWAY_UPDATE_GOLDEN=1 (writes tests/data/render_golden.png) and look at it.
TEST(Render, GoldenImage) {
  Rig rig(256);
  rig.renderer.set_pose(0, test::bent_pose(rig.tree, 0.05f));
  const Image img = rig.draw(rig.camera("front"));
  const std::filesystem::path golden = std::filesystem::path(TREESWAY_SOURCE_DIR) / "tests/data/render_golden.png";
  if (std::getenv("TREESWAY_UPDATE_GOLDEN")) {
    write_png(golden, img);
    GTEST_SKIP() << "wrote " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << "missing " << golden << "; run with TREESWAY_UPDATE_GOLDEN=1";
  Image ref = load_image_rgba(golden, "golden image");
  Image ref_rgb(ref.width, ref.height, 3);
  for (size_t i = 0, j = 0; i < ref.pixels.size(); i += 4, j += 3)
    ref_rgb.pixels[j] = ref.pixels[i], ref_rgb.pixels[j + 1] = ref.pixels[i + 1], ref_rgb.pixels[j + 2] = ref.pixels[i + 2];
  const double diff = differing_fraction(img, ref_rgb, 24);
  if (diff > 0.01) write_png(std::filesystem::temp_directory_path() / "render_golden_actual.png", img);
  EXPECT_LE(diff, 0.01) << "differs from " << golden << "; the actual image is in "
                        << (std::filesystem::temp_directory_path() / "render_golden_actual.png");
}

TEST(Render, UnreadableLeafTextureIsAClearInputError) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_THROW(load_image_rgba(dir / "no-such-leaf.png", "--leaf-texture"), InputError);
  const auto bad = dir / "treesway-not-a-png.png";
  std::ofstream(bad) << "this is not an image";
  try {
    load_image_rgba(bad, "--leaf-texture");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--leaf-texture"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos);
  }
  std::filesystem::remove(bad);
}

TEST(Render, SpeciesLooksGetTheirOwnTextures) {
  // Two species with different leaf shapes and bark render differently; the same look twice
  // renders the same (textures are deterministic per seed).
  context().make_current();
  auto frame = [](LeafShape shape, BarkPattern bark, uint64_t seed) {
    render::RendererOptions o;
    o.width = 160;
    o.height = 120;
    o.texture_size = 64;
    o.texture_seed = seed;
    render::Renderer r(o);
    const TreeParams p = load_preset("maple");
    const Tree tree = generate_tree(p, 1);
    render::SpeciesLook look = render::species_look(p);
    look.leaf_shape = shape;
    look.bark = bark;
    r.add_species(tree, build_bark_mesh(tree.skeleton, {}), build_leaf_model(p.leaves.aspect, p.leaves.crossed), look);
    r.add_tree(0, Mat4(1.0f));
    r.render(render::make_camera(render::CameraParams{}, r.bounds(), 0.0, 160.0f / 120.0f));
    return r.read_pixels();
  };
  const Image a = frame(LeafShape::palmate, BarkPattern::smooth, 1), b = frame(LeafShape::palmate, BarkPattern::smooth, 1);
  EXPECT_EQ(a.pixels, b.pixels);
  const Image c = frame(LeafShape::lanceolate, BarkPattern::plated, 1);
  EXPECT_NE(a.pixels, c.pixels);
}

// The whole chain with a real species: Scene (tree + wind + solver) -> renderer.
namespace {
Image scene_frame_after(double wind_speed, double seconds) {
  context().make_current();
  SceneDesc desc = scene_from_preset("birch", 1);
  desc.wind.mean_speed = wind_speed;
  Scene scene(desc);
  render::RendererOptions o;
  o.width = o.height = 128;
  o.shadow_map_size = 512;
  render::Renderer r(o);
  render::add_scene(r, scene);
  const render::Bounds b = r.bounds();
  for (int i = 0; i < int(seconds * 30.0); ++i) scene.step(1.0 / 30.0);
  render::update_poses(r, scene);
  r.render(render::make_camera(render::CameraParams{}, b, 0.0, 1.0f));
  return r.read_pixels();
}
}  // namespace

TEST(RenderScene, WindMovesPixelsAndZeroWindDoesNot) {
  // Both calm frames go through the solver: its pose at rest differs from the skeleton's own
  // rest pose by the rounding of the composed rotations (~5e-6 m), which can flip an edge pixel.
  const Image calm0 = scene_frame_after(0.0, 0.5), calm1 = scene_frame_after(0.0, 1.5);
  EXPECT_EQ(differing_fraction(calm0, calm1, 0), 0.0) << "no wind, no motion";
  const Image windy0 = scene_frame_after(12.0, 0.0), windy1 = scene_frame_after(12.0, 1.5);
  EXPECT_GT(differing_fraction(windy0, windy1, 24), 0.003) << "a 12 m/s wind must sway the birch";
}

TEST(Render, MultisamplingWithAlphaToCoverageSmoothsLeafEdges) {
  // On a plain background (no sky, no ground) an aliased frame has only background pixels and
  // surface pixels; antialiasing adds edge pixels partly covered: close to, but not exactly,
  // the background colour.
  auto near_background = [](const Image& img) {
    const uint8_t* bg = img.at(0, 0);
    size_t n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(img.at(x, y)[c]) - int(bg[c])));
        n += d > 2 && d < 100;  // up to about 40 % coverage of a dark leaf
      }
    return n;
  };
  render::DrawOptions d;
  d.sky = d.ground = false;
  Rig aliased(160, 1), smooth(160, 4);
  const size_t a = near_background(aliased.draw(aliased.camera("close"), d));
  const size_t s = near_background(smooth.draw(smooth.camera("close"), d));
  RecordProperty("aliased_edge_pixels", int(a));
  RecordProperty("multisampled_edge_pixels", int(s));
  EXPECT_GT(s, 3 * a + 50) << "aliased " << a << ", multisampled " << s;
}
