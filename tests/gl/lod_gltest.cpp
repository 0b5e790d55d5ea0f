// LOD quality (tree/lod.h, render/lod_bake.h, render/impostor.h): each level, the impostor
// included, rendered at its switching distance against the full tree from the same camera;
// the mean per-pixel difference over the tree's pixels stays below a stated bound, and the
// covered area stays close. Also: the card texture and the impostor atlas repeat.
//
// The view: the reference screen of LodOptions (1080 rows, 40 degree vertical field of view)
// cut down to a square around the tree, so the tree has exactly the pixel height it has on
// that screen at the switching distance (switch_height_px), at a fraction of the cost.
//
// TREESWAY_LOD_SWEEP=1 also prints the error at other tree heights (what the switching
// heights were chosen from, bench/results/lod.md); TREESWAY_LOD_OUT=DIR writes the images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "gl/gl_context.h"
#include "treesway/render/egl_context.h"
#include "treesway/render/impostor.h"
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

/// Seed 1 of `preset`; its mesh levels and card texture only with `lods`.
Species make(const std::string& preset, bool lods = true) {
  Species s;
  s.params = load_preset(preset);
  s.tree = generate_tree(s.params, 1);
  s.bark = build_bark_mesh(s.tree.skeleton);
  s.leaf_model = build_leaf_model(s.params.leaves.aspect, s.params.leaves.crossed);
  s.look = render::species_look(s.params);
  if (!lods) return s;
  s.lods = build_tree_lods(s.tree, s.bark, s.leaf_model);
  s.cards = render::bake_card_texture(s.tree, s.lods, s.look);
  return s;
}

/// The tree `px` pixels tall on the reference screen, cut to a square of 1.3 x px: what that
/// screen shows of it. Seen from the front (-y, azimuth -90 degrees from +x) at the height of
/// its middle unless `azimuth_deg` / `elevation_deg` (above the horizontal) say otherwise.
render::Camera view(const Species& s, float px, int& side, float azimuth_deg = -90.0f, float elevation_deg = 0.0f) {
  const LodOptions& o = s.lods.options;
  const float h = tree_height(s.tree);
  side = int(std::lround(1.3f * px / 4.0f)) * 4;
  const float t = std::tan(0.5f * float(radians(double(o.fov_deg))));
  const float dist = h * float(o.screen_height_px) / (2.0f * t * px);
  render::Camera cam;
  cam.fov_deg = float(degrees(2.0 * std::atan(double(t) * side / o.screen_height_px)));
  cam.target = Vec3(0.0f, 0.0f, 0.5f * h);
  const float az = float(radians(double(azimuth_deg))), el = float(radians(double(elevation_deg)));
  cam.eye = cam.target + dist * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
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

/// The full tree drawn by a renderer of its own, `side` pixels square, as the impostor level
/// draws it too: one species, one tree; `draw_at(cam, 0)` is full detail, `draw_at(cam, 3)`
/// the impostor card from the species' atlas (baked on its first use, RendererOptions'
/// defaults: 8 views, 256 px high).
struct FullAndImpostor {
  render::Renderer r;
  FullAndImpostor(const Species& s, int side) : r([side] {
    render::RendererOptions ro;
    ro.width = ro.height = side;
    return ro;
  }()) {
    r.add_tree(r.add_species(s.tree, s.bark, s.leaf_model, s.look), Mat4(1.0f));
  }
  Image draw_at(const render::Camera& cam, int pin) {
    render::DrawOptions d;
    d.transparent = true;
    d.lod.pin = pin;
    r.render(cam, d);
    EXPECT_EQ(r.stats().per_level[size_t(pin)], 1u) << "drawn at level " << pin;
    return r.read_pixels_rgba();
  }
};

/// `img` averaged over blocks of k x k pixels (premultiplied colour and alpha alike, so that
/// compare() composites it over grey as it would the full image): what stays of its shape
/// when leaf-sized detail is blurred away.
Image blocks(const Image& img, int k) {
  Image out(img.width / k, img.height / k, 4);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) sum += img.at(k * x + dx, k * y + dy)[c];
        out.at(x, y)[c] = uint8_t((sum + k * k / 2) / (k * k));
      }
  return out;
}

/// Two images side by side (a's width + b's), for looking at.
Image side_by_side(const Image& a, const Image& b) {
  Image out(a.width + b.width, std::max(a.height, b.height), 4);
  for (int y = 0; y < a.height; ++y) std::copy_n(a.at(0, y), 4 * a.width, out.at(0, y));
  for (int y = 0; y < b.height; ++y) std::copy_n(b.at(0, y), 4 * b.width, out.at(a.width, y));
  return out;
}

// The bound: at its switching distance a level differs from the full tree by less than this
// mean per channel over the tree's pixels (0..1), and covers kCoverage[level - 1] of the full
// tree's pixels. For scale, the full tree against itself with the eye moved by half a pixel
// differs by 0.02 .. 0.07 at 280 px (maple the most) and 0.016 .. 0.037 at 120 px. Level 1's
// error falls fast with distance (oak: 0.067 at 360 px, 0.035 at 240, 0.013 at 160), level 2's
// slowly (oak: 0.095 at 240 px, 0.083 at 160, 0.078 at 100); the switching heights
// (LodOptions::switch_height_px, 280 and 120 px) keep every preset within these bounds.
// Measured (bench/results/lod.md): level 1 0.033-0.087 (maple), coverage 0.97-1.05; level 2,
// its card texture fitted to the whole tree (render/lod_bake.h), 0.065-0.100 (willow),
// coverage 0.74-1.01 (birch and oak keep their unfitted outline: growing it costs them more
// error than the gaps it fills).
constexpr double kMaxMeanDifference[2] = {0.09, 0.105};
constexpr double kCoverage[2][2] = {{0.9, 1.15}, {0.7, 1.15}};

/// `cam` moved sideways (+x) by half a pixel of a `side`-pixel square at its target: the
/// measure's floor is the full tree against itself seen so.
render::Camera half_a_pixel_over(const render::Camera& cam, int side) {
  render::Camera moved = cam;
  const float shift = 0.5f * glm::length(cam.eye - cam.target) * 2.0f * std::tan(0.5f * float(radians(double(cam.fov_deg)))) / float(side);
  moved.eye.x += shift;
  moved.target.x += shift;
  return moved;
}

/// A quality test per preset (the parameter): the shared context made current; under the
/// sanitizers (ten times slower) birch alone.
class PresetQuality : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    context().make_current();
    if (std::getenv("TREESWAY_SANITIZED") && std::string(GetParam()) != "birch") GTEST_SKIP() << "sanitizer build: birch only";
  }
};

}  // namespace

class LodQuality : public PresetQuality {};

TEST_P(LodQuality, EachLevelAtItsSwitchingDistance) {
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
    EXPECT_GT(d.coverage, kCoverage[level - 1][0]) << GetParam() << " level " << level;
    EXPECT_LT(d.coverage, kCoverage[level - 1][1]) << GetParam() << " level " << level;
    // Not empty: the tree covers a good share of its square.
    EXPECT_GT(d.pixels, size_t(side) * size_t(side) / 20);
  }
  if (std::getenv("TREESWAY_LOD_SWEEP")) {
    // The measure's floor: the full tree against itself with the eye moved by half a pixel.
    for (float px : {280.0f, 120.0f}) {
      int side = 0;
      const render::Camera cam = view(s, px, side);
      const Difference d = compare(draw(s, 0, cam, side), draw(s, 0, half_a_pixel_over(cam, side), side));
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

namespace {

// The impostor level (render/impostor.h) takes over below the renderer's impostor_px (100 px
// tall in the frame drawn). Its weak points are the views between the atlas's baked ones
// (8 azimuths, 45 degrees apart: the card blends the two either side) and views from above
// (the atlas is baked horizontally; the card only turns about the vertical axis). Measured
// from these, at the switching height: on a baked view (-90: view 6), half-way between two
// (-67.5), a quarter of the way and from 15 degrees above, and half-way from 30 above.
struct ImpostorView {
  float azimuth_deg, elevation_deg;
};
constexpr ImpostorView kImpostorViews[] = {{-90.0f, 0.0f}, {-67.5f, 0.0f}, {-78.75f, 15.0f}, {-67.5f, 30.0f}};
const float kImpostorPx = render::LodOptions{}.impostor_px;

// The bound at the impostor's switching height, for every view above, and its coverage range
// (measured, bench/results/lod.md: 0.034-0.058, birch the most, from 30 degrees above; coverage
// 0.73-0.93, lowest from 30 degrees above, where the upright card is foreshortened and the
// crown seen from above is not). For scale: the full tree half a pixel over differs by
// 0.016-0.024 at 100 px. At 160 px the maple's impostor still differs by 0.08 and at 240 px
// by 0.11 (the others 0.03-0.09); below 100 px every error grows again (60 px: 0.03-0.09):
// 100 px is kept as the switching height. A card 25 % too wide measures coverage 1.06-1.17,
// which the upper coverage bound or the check below catches (every preset failed with that
// break); a view off by one fails the check below for every preset.
constexpr double kMaxImpostorDifference = 0.07;
constexpr double kImpostorCoverage[2] = {0.65, 1.1};
constexpr int kBlock = 6;

}  // namespace

class ImpostorQuality : public PresetQuality {};

TEST_P(ImpostorQuality, AtItsSwitchingDistanceFromSeveralViews) {
  const Species s = make(GetParam(), false);
  int side = 0;
  view(s, kImpostorPx, side);
  FullAndImpostor fi(s, side);
  for (const ImpostorView& v : kImpostorViews) {
    const render::Camera cam = view(s, kImpostorPx, side, v.azimuth_deg, v.elevation_deg);
    const Image full = fi.draw_at(cam, 0), imp = fi.draw_at(cam, 3);
    const Difference d = compare(full, imp), shape = compare(blocks(full, kBlock), blocks(imp, kBlock));
    std::printf("%-7s impostor at %.0f px, azimuth %6.2f, elevation %4.1f: mean difference %.4f over %zu px, coverage %.3f; "
                "in %d px blocks %.4f\n",
                GetParam(), double(kImpostorPx), double(v.azimuth_deg), double(v.elevation_deg), d.mean, d.pixels, d.coverage, kBlock,
                shape.mean);
    char name[96];
    std::snprintf(name, sizeof name, "%s_imp_az%03d_el%02d_full_vs_imp.png", GetParam(), int(std::lround(v.azimuth_deg + 360.0f)) % 360,
                  int(v.elevation_deg));
    save(side_by_side(full, imp), name);
    EXPECT_LT(d.mean, kMaxImpostorDifference) << GetParam() << " azimuth " << v.azimuth_deg << " elevation " << v.elevation_deg;
    EXPECT_GT(d.coverage, kImpostorCoverage[0]) << GetParam() << " azimuth " << v.azimuth_deg << " elevation " << v.elevation_deg;
    EXPECT_LT(d.coverage, kImpostorCoverage[1]) << GetParam() << " azimuth " << v.azimuth_deg << " elevation " << v.elevation_deg;
    EXPECT_GT(d.pixels, size_t(side) * size_t(side) / 20);
  }
  {
    // The impostor shows the view it should: in blocks, without the haze that greys a tree
    // 300 m off, it is nearer the full tree from its own azimuth than from 45 degrees to
    // either side (an atlas view off by one, or turned the wrong way, fails this).
    fi.r.lighting().fog_distance_m = 1e7f;
    const float az = -67.5f;
    const Image imp = fi.draw_at(view(s, kImpostorPx, side, az), 3);
    double d[3];
    for (int k = 0; k < 3; ++k)
      d[k] = compare(blocks(fi.draw_at(view(s, kImpostorPx, side, az + 45.0f * float(k - 1)), 0), kBlock), blocks(imp, kBlock)).mean;
    std::printf("%-7s impostor from azimuth %.1f against the full tree from %.1f / %.1f / %.1f, in %d px blocks, no haze: %.4f / %.4f / %.4f\n",
                GetParam(), double(az), double(az - 45.0f), double(az), double(az + 45.0f), kBlock, d[0], d[1], d[2]);
    EXPECT_LT(d[1], d[0]) << GetParam() << ": the impostor looks more like the tree 45 degrees clockwise";
    EXPECT_LT(d[1], d[2]) << GetParam() << ": the impostor looks more like the tree 45 degrees counter-clockwise";
    fi.r.lighting() = render::Lighting{};
  }
  if (std::getenv("TREESWAY_LOD_SWEEP")) {
    {
      // The floor at the switching height: the full tree against itself half a pixel over.
      const render::Camera cam = view(s, kImpostorPx, side);
      const Difference d = compare(fi.draw_at(cam, 0), fi.draw_at(half_a_pixel_over(cam, side), 0));
      std::printf("floor %-7s at %4.0f px: full vs full half a pixel over: mean difference %.4f, coverage %.3f\n", GetParam(),
                  double(kImpostorPx), d.mean, d.coverage);
    }
    for (float px : {240.0f, 160.0f, 100.0f, 60.0f, 40.0f}) {
      view(s, px, side);
      FullAndImpostor at(s, side);
      for (const ImpostorView& v : {ImpostorView{-90.0f, 0.0f}, ImpostorView{-67.5f, 0.0f}, ImpostorView{-67.5f, 30.0f}}) {
        const render::Camera cam = view(s, px, side, v.azimuth_deg, v.elevation_deg);
        const Difference d = compare(at.draw_at(cam, 0), at.draw_at(cam, 3));
        std::printf("sweep %-7s impostor at %4.0f px, azimuth %6.2f, elevation %4.1f: mean difference %.4f, coverage %.3f\n", GetParam(),
                    double(px), double(v.azimuth_deg), double(v.elevation_deg), d.mean, d.coverage);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, ImpostorQuality, ::testing::Values("oak", "maple", "birch", "willow", "spruce", "pine"));

// The atlas of a real species is a pure function of its tree: the maple of seed 1 baked by
// two renderers gives the same bytes in every image, the maple of seed 2 other ones.
TEST(ImpostorBake, AtlasIsTheSameBytesForTheSameSeed) {
  context().make_current();
  const TreeParams p = load_preset("maple");
  const Mesh leaf = build_leaf_model(p.leaves.aspect, p.leaves.crossed);
  const render::SpeciesLook look = render::species_look(p);
  render::RendererOptions o;
  o.impostor_size = 128;  // the bake's path at half the default cell height: cheaper, as telling
  const Tree t1 = generate_tree(p, 1), t2 = generate_tree(p, 2);
  const Mesh bark1 = build_bark_mesh(t1.skeleton);
  const render::ImpostorAtlas a = render::bake_impostor_atlas(t1, bark1, leaf, look, o);
  const render::ImpostorAtlas b = render::bake_impostor_atlas(t1, bark1, leaf, look, o);
  const render::ImpostorAtlas c = render::bake_impostor_atlas(t2, build_bark_mesh(t2.skeleton), leaf, look, o);
  ASSERT_EQ(a.color.width, b.color.width);
  ASSERT_EQ(a.color.height, b.color.height);
  EXPECT_EQ(a.half_width_m, b.half_width_m);
  EXPECT_EQ(a.color.pixels, b.color.pixels);
  EXPECT_EQ(a.normal.pixels, b.normal.pixels);
  EXPECT_EQ(a.depth.pixels, b.depth.pixels);
  EXPECT_TRUE(a.color.pixels != c.color.pixels) << "another seed, another tree, another atlas";
}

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

