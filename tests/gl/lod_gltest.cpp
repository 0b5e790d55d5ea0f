// LOD quality (tree/lod.h, render/lod_bake.h): each level rendered at its switching distance
// against the full tree from the same camera; the mean per-pixel difference over the tree's
// pixels stays below a stated bound, and the covered area stays close.
//
// The view: the reference screen of LodOptions (1080 rows, 40 degree vertical field of view)
// cut down to a square around the tree, so the tree has exactly the pixel height it has on
// that screen at the switching distance (switch_height_px), at a fraction of the cost.
//
// TREESWAY_LOD_SWEEP=1 also prints the error at other tree heights (what the switching
// heights were chosen from, bench/results/lod.md); TREESWAY_LOD_OUT=DIR writes the images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "gl/gl_context.h"
#include "treesway/render/egl_context.h"
#include "treesway/render/lod_bake.h"
#include "treesway/render/renderer.h"
#include "treesway/tree/lod.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

render::EglContext& context() { return test::gl_context(); }

struct Species {
  TreeParams params;
  Tree tree;
  Mesh bark, leaf_model;
  TreeLods lods;
  render::SpeciesLook look;
  Image cards;
};

Species make(const std::string& preset) {
  Species s;
  s.params = load_preset(preset);
  s.tree = generate_tree(s.params, 1);
  s.bark = build_bark_mesh(s.tree.skeleton);
  s.leaf_model = build_leaf_model(s.params.leaves.aspect, s.params.leaves.crossed);
  s.lods = build_tree_lods(s.tree, s.bark, s.leaf_model);
  s.look = render::species_look(s.params);
  s.cards = render::bake_card_texture(s.tree, s.lods, s.look);
  return s;
}

/// The tree `px` pixels tall on the reference screen, from the front (-y), cut to a square
/// of 1.3 x px: what that screen shows of it.
render::Camera view(const Species& s, float px, int& side) {
  const LodOptions& o = s.lods.options;
  const float h = tree_height(s.tree);
  side = int(std::lround(1.3f * px / 4.0f)) * 4;
  const float t = std::tan(0.5f * float(radians(double(o.fov_deg))));
  const float dist = h * float(o.screen_height_px) / (2.0f * t * px);
  render::Camera cam;
  cam.fov_deg = float(degrees(2.0 * std::atan(double(t) * side / o.screen_height_px)));
  cam.target = Vec3(0.0f, 0.0f, 0.5f * h);
  cam.eye = cam.target + Vec3(0.0f, -dist, 0.0f);
  cam.near_m = std::max(0.05f, dist - 2.0f * h);
  cam.far_m = dist + 2.0f * h;
  return cam;
}

Image draw(const Species& s, int level, const render::Camera& cam, int side) {
  const LodLevel& L = s.lods.levels[size_t(level)];
  render::RendererOptions ro;
  ro.width = ro.height = side;
  if (L.cards) ro.leaf_texture = s.cards;
  render::Renderer r(ro);
  const size_t sp = r.add_species(L.leaf_tree(s.tree.skeleton), L.bark, L.leaf_model, render::lod_look(s.look, s.lods, level));
  r.add_tree(sp, Mat4(1.0f));
  render::DrawOptions d;
  d.transparent = true;
  r.render(cam, d);
  return r.read_pixels_rgba();
}

struct Difference {
  double mean = 0.0;      ///< mean |difference| per channel over the tree's pixels, 0..1
  double coverage = 0.0;  ///< covered pixels (alpha > 127) of b over those of a
  size_t pixels = 0;
};

/// Both images over a mid-grey background (the resolve premultiplied their colour), compared
/// over the pixels either covers.
Difference compare(const Image& a, const Image& b) {
  Difference d;
  double sum = 0.0;
  size_t cov_a = 0, cov_b = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const uint8_t *p = a.at(x, y), *q = b.at(x, y);
      cov_a += p[3] > 127;
      cov_b += q[3] > 127;
      if (p[3] == 0 && q[3] == 0) continue;
      ++d.pixels;
      for (int c = 0; c < 3; ++c) {
        const double u = p[c] + 128.0 * (255 - p[3]) / 255.0, v = q[c] + 128.0 * (255 - q[3]) / 255.0;
        sum += std::abs(u - v) / 255.0;
      }
    }
  d.mean = d.pixels ? sum / (3.0 * double(d.pixels)) : 0.0;
  d.coverage = cov_a ? double(cov_b) / double(cov_a) : 0.0;
  return d;
}

void save(const Image& img, const std::string& name) {
  const char* dir = std::getenv("TREESWAY_LOD_OUT");
  if (!dir) return;
  std::filesystem::create_directories(dir);
  write_png(std::filesystem::path(dir) / name, img);
}

// The bound: at its switching distance a level differs from the full tree by less than this
// mean per channel over the tree's pixels (0..1), and covers 55 .. 125 % of the full tree's
// pixels. For scale, the full tree against itself with the eye moved by half a pixel differs
// by 0.02 .. 0.07 at 280 px (maple the most) and 0.016 .. 0.037 at 120 px. Level 1's error
// falls fast with distance (oak: 0.067 at 360 px, 0.035 at 240, 0.013 at 160), level 2's
// slowly (oak: 0.095 at 240 px, 0.083 at 160, 0.078 at 100); the switching heights
// (LodOptions::switch_height_px, 280 and 120 px) keep every preset within these bounds
// (bench/results/lod.md has every figure).
constexpr double kMaxMeanDifference[2] = {0.09, 0.115};  // level 1: the full-crown maple (issue 11) measures 0.087

}  // namespace

class LodQuality : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override { context().make_current(); }
};

TEST_P(LodQuality, EachLevelAtItsSwitchingDistance) {
  // Under the sanitizers (ten times slower) one species is enough.
  if (std::getenv("TREESWAY_SANITIZED") && std::string(GetParam()) != "birch") GTEST_SKIP() << "sanitizer build: birch only";
  const Species s = make(GetParam());
  save(s.cards, std::string(GetParam()) + "_cards.png");
  for (int level = 1; level < kLodLevels; ++level) {
    int side = 0;
    const float px = s.lods.options.switch_height_px[size_t(level - 1)];
    const render::Camera cam = view(s, px, side);
    const Image full = draw(s, 0, cam, side), lod = draw(s, level, cam, side);
    const Difference d = compare(full, lod);
    std::printf("%-7s level %d at %.0f m (%.0f px tall): mean difference %.4f over %zu px, coverage %.3f, triangles %.1f %%\n",
                GetParam(), level, double(s.lods.levels[size_t(level)].switch_distance_m), double(px), d.mean, d.pixels,
                d.coverage, 100.0 * double(s.lods.levels[size_t(level)].triangles()) / double(s.lods.levels[0].triangles()));
    save(full, std::string(GetParam()) + "_L" + std::to_string(level) + "_full.png");
    save(lod, std::string(GetParam()) + "_L" + std::to_string(level) + "_lod.png");
    EXPECT_LT(d.mean, kMaxMeanDifference[level - 1]) << GetParam() << " level " << level;
    EXPECT_GT(d.coverage, 0.55) << GetParam() << " level " << level;
    EXPECT_LT(d.coverage, 1.25) << GetParam() << " level " << level;
    // Not empty: the tree covers a good share of its square.
    EXPECT_GT(d.pixels, size_t(side) * size_t(side) / 20);
  }
  if (std::getenv("TREESWAY_LOD_SWEEP")) {
    // The measure's floor: the full tree against itself with the eye moved by half a pixel.
    for (float px : {280.0f, 120.0f}) {
      int side = 0;
      const render::Camera cam = view(s, px, side);
      render::Camera moved = cam;
      const float shift = 0.5f * glm::length(cam.eye - cam.target) * 2.0f * std::tan(0.5f * float(radians(double(cam.fov_deg)))) / float(side);
      moved.eye.x += shift;
      moved.target.x += shift;
      const Difference d = compare(draw(s, 0, cam, side), draw(s, 0, moved, side));
      std::printf("floor %-7s at %4.0f px: full vs full half a pixel over: mean difference %.4f, coverage %.3f\n", GetParam(),
                  double(px), d.mean, d.coverage);
    }
    for (int level = 1; level < kLodLevels; ++level)
      for (float px : {720.0f, 480.0f, 360.0f, 240.0f, 160.0f, 100.0f}) {
        int side = 0;
        const render::Camera cam = view(s, px, side);
        const Difference d = compare(draw(s, 0, cam, side), draw(s, level, cam, side));
        std::printf("sweep %-7s level %d at %4.0f px: mean difference %.4f, coverage %.3f\n", GetParam(), level, double(px), d.mean,
                    d.coverage);
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, LodQuality, ::testing::Values("oak", "maple", "birch", "willow", "spruce", "pine"));

TEST(LodBake, CardTextureIsDeterministicAndHoldsTheLeaves) {
  context().make_current();
  const Species a = make("birch");
  const Image b = render::bake_card_texture(a.tree, a.lods, a.look);
  ASSERT_EQ(a.cards.width, b.width);
  ASSERT_EQ(a.cards.height, b.height);
  EXPECT_EQ(a.cards.pixels, b.pixels);
  // Some of it is leaf (opaque, green above red and blue), some of it empty.
  size_t opaque = 0, empty = 0, green = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      const uint8_t* p = b.at(x, y);
      opaque += p[3] > 200;
      empty += p[3] == 0;
      green += p[3] > 200 && p[1] > p[0] && p[1] > p[2];
    }
  const size_t n = size_t(b.width) * size_t(b.height);
  EXPECT_GT(opaque, n / 50);
  EXPECT_GT(empty, n / 20);
  EXPECT_GT(green, opaque / 2);
}
