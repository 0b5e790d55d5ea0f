// The procedural species textures (io/textures.h) and the crown light (tree/appearance.h).
// TREESWAY_TEXTURE_DUMP=<dir> also writes every texture there as PNG, to look at them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "treesway/core/error.h"
#include "treesway/io/textures.h"
#include "treesway/tree/appearance.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

const LeafShape kShapes[] = {LeafShape::ovate, LeafShape::lobed, LeafShape::palmate, LeafShape::lanceolate, LeafShape::needles,
                             LeafShape::long_needles};
const BarkPattern kBarks[] = {BarkPattern::furrowed, BarkPattern::plated, BarkPattern::birch,
                              BarkPattern::ridged,   BarkPattern::scaly,  BarkPattern::smooth};

void dump(const Image& img, const std::string& name) {
  if (const char* dir = std::getenv("TREESWAY_TEXTURE_DUMP")) write_png(std::filesystem::path(dir) / (name + ".png"), img);
}

// Share of texels with alpha >= 0.5.
double coverage(const Image& img) {
  size_t n = 0;
  for (size_t i = 3; i < img.pixels.size(); i += 4) n += img.pixels[i] >= 128;
  return static_cast<double>(n) / static_cast<double>(img.pixels.size() / 4);
}

}  // namespace

TEST(Textures, LeavesAreDeterministicAndDifferPerShape) {
  std::vector<std::string> pngs;
  for (LeafShape s : kShapes) {
    const LeafTextures a = make_leaf_textures(s, 0.6f, 64, 3), b = make_leaf_textures(s, 0.6f, 64, 3);
    EXPECT_EQ(encode_png(a.albedo), encode_png(b.albedo)) << to_string(s);
    EXPECT_EQ(encode_png(a.normal), encode_png(b.normal)) << to_string(s);
    EXPECT_NE(a.albedo.pixels, make_leaf_textures(s, 0.6f, 64, 4).albedo.pixels) << to_string(s) << ": the seed changes it";
    pngs.push_back(encode_png(a.albedo));
  }
  for (size_t i = 0; i < pngs.size(); ++i)
    for (size_t j = i + 1; j < pngs.size(); ++j) EXPECT_NE(pngs[i], pngs[j]) << i << " vs " << j;
}

TEST(Textures, LeafOutlinesCoverWhatTheCrownModelAssumes) {
  // The card aspects of the presets; leaf_card_fill must match the drawn outline.
  const std::pair<LeafShape, float> cases[] = {{LeafShape::ovate, 0.75f},      {LeafShape::lobed, 0.55f},
                                               {LeafShape::palmate, 1.0f},     {LeafShape::lanceolate, 0.16f},
                                               {LeafShape::needles, 0.45f},    {LeafShape::long_needles, 0.6f}};
  for (auto [shape, aspect] : cases) {
    const LeafTextures t = make_leaf_textures(shape, aspect, 256, 1);
    dump(t.albedo, std::string("leaf_") + to_string(shape));
    dump(t.normal, std::string("leaf_") + to_string(shape) + "_normal");
    const double c = coverage(t.albedo);
    std::printf("[texture] %-12s covers %.3f of its card (leaf_card_fill %.3f)\n", to_string(shape), c, leaf_card_fill(shape));
    EXPECT_NEAR(c, leaf_card_fill(shape), 0.02) << to_string(shape);
    // Transparent all round the card's border except where the stalk or the shoot leaves it.
    const Image& a = t.albedo;
    for (int x = 0; x < a.width; ++x) EXPECT_EQ(a.at(x, 0)[3], 0) << to_string(shape) << ": the tip row, x " << x;
    EXPECT_EQ(a.at(0, a.height / 2)[3], 0) << to_string(shape);
    EXPECT_GT(t.mean.y, 0.5f);
    EXPECT_LT(t.mean.y, 1.0f);
  }
}

TEST(Textures, BarkIsDeterministicTilesAndDiffersPerSpecies) {
  std::vector<std::string> pngs;
  for (BarkPattern b : kBarks) {
    const Vec3 color(0.4f, 0.32f, 0.25f);
    const BarkTextures t = make_bark_textures(b, color, 128, 5), again = make_bark_textures(b, color, 128, 5);
    EXPECT_EQ(encode_png(t.albedo), encode_png(again.albedo)) << to_string(b);
    EXPECT_EQ(encode_png(t.normal), encode_png(again.normal)) << to_string(b);
    EXPECT_EQ(encode_png(t.orm), encode_png(again.orm)) << to_string(b);
    EXPECT_NE(t.albedo.pixels, make_bark_textures(b, color, 128, 6).albedo.pixels) << to_string(b);
    pngs.push_back(encode_png(t.albedo));
    // Tiles: the first and last columns (and rows) are neighbours, so they differ about as
    // much as any two neighbouring columns, far less than unrelated texels.
    auto column_diff = [&](int x0, int x1) {
      double d = 0;
      for (int y = 0; y < t.albedo.height; ++y)
        for (int c = 0; c < 3; ++c) d += std::abs(t.albedo.at(x0, y)[c] - t.albedo.at(x1, y)[c]);
      return d;
    };
    EXPECT_LT(column_diff(0, 127), 3.0 * column_diff(0, 1) + 200.0) << to_string(b);
    EXPECT_EQ(t.base_albedo.empty(), b != BarkPattern::birch) << to_string(b);
  }
  for (size_t i = 0; i < pngs.size(); ++i)
    for (size_t j = i + 1; j < pngs.size(); ++j) EXPECT_NE(pngs[i], pngs[j]) << i << " vs " << j;
  // The presets' bark at full size, to look at.
  if (std::getenv("TREESWAY_TEXTURE_DUMP"))
    for (const char* name : {"oak", "maple", "birch", "willow", "spruce", "pine"}) {
      const TreeParams p = load_preset(name);
      const BarkTextures t = make_bark_textures(resolve_bark_pattern(p.bark, p.name), p.bark_color, 512, 1);
      dump(t.albedo, std::string("bark_") + name);
      dump(t.normal, std::string("bark_") + name + "_normal");
      if (!t.base_albedo.empty()) dump(t.base_albedo, std::string("bark_") + name + "_base");
    }
}

TEST(Textures, BirchBarkIsWhiteWithDarkLenticels) {
  const BarkTextures t = make_bark_textures(BarkPattern::birch, Vec3(0.86f, 0.84f, 0.80f), 256, 1);
  size_t dark = 0, light = 0;
  for (size_t i = 0; i < t.albedo.pixels.size(); i += 3) {
    const int g = t.albedo.pixels[i + 1];
    dark += g < 60;
    light += g > 170;
  }
  const double n = static_cast<double>(t.albedo.pixels.size() / 3);
  EXPECT_GT(double(light) / n, 0.6);
  EXPECT_GT(double(dark) / n, 0.02);
  EXPECT_LT(double(dark) / n, 0.25);
}

TEST(Textures, BadSizesAreInputErrors) {
  EXPECT_THROW(make_leaf_textures(LeafShape::ovate, 0.5f, 100, 1), InputError);
  EXPECT_THROW(make_leaf_textures(LeafShape::ovate, 0.5f, 8, 1), InputError);
  EXPECT_THROW(make_bark_textures(BarkPattern::plated, Vec3(0.3f), 8192, 1), InputError);
}

TEST(Textures, GltfImagesAreFlippedAndTheirNormalsFollow) {
  const LeafTextures t = make_leaf_textures(LeafShape::lobed, 0.55f, 32, 1);
  const Image g = gltf_texture_image(t.normal, true);
  for (int c = 0; c < 4; ++c) {
    const int want = c == 1 ? 255 - t.normal.at(3, 31)[c] : t.normal.at(3, 31)[c];
    EXPECT_EQ(g.at(3, 0)[c], want) << c;
  }
  EXPECT_EQ(gltf_texture_image(t.albedo, false).at(5, 0)[3], t.albedo.at(5, 31)[3]);
}

TEST(Appearance, NamesResolveToTheSpecies) {
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "oak", false), LeafShape::lobed);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "Red Maple", false), LeafShape::palmate);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "weeping willow", false), LeafShape::lanceolate);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "scots pine", true), LeafShape::long_needles);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "spruce", true), LeafShape::needles);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "my tree", true), LeafShape::needles);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::automatic, "my tree", false), LeafShape::ovate);
  EXPECT_EQ(resolve_leaf_shape(LeafShape::palmate, "oak", false), LeafShape::palmate);
  EXPECT_EQ(resolve_bark_pattern(BarkPattern::automatic, "birch"), BarkPattern::birch);
  EXPECT_EQ(resolve_bark_pattern(BarkPattern::automatic, "pine"), BarkPattern::plated);
  EXPECT_EQ(resolve_bark_pattern(BarkPattern::scaly, "oak"), BarkPattern::scaly);
  EXPECT_THROW(parse_leaf_shape("round"), InputError);
  EXPECT_THROW(parse_bark_pattern("cork"), InputError);
}

TEST(Appearance, TreeFileKeysChooseShapeBarkAndSeason) {
  const TreeParams p = parse_tree_params("name = \"x\"\n[leaves]\nshape = \"palmate\"\nseason = \"autumn\"\n[trunk]\nbark = \"scaly\"\n", "x.toml");
  EXPECT_EQ(p.leaves.shape, LeafShape::palmate);
  EXPECT_EQ(p.leaves.season, LeafSeason::autumn);
  EXPECT_EQ(p.bark, BarkPattern::scaly);
  try {
    parse_tree_params("[leaves]\nshape = \"round\"\n", "y.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("y.toml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("lobed"), std::string::npos) << m;
  }
}

TEST(Appearance, CrownInteriorIsDarkerThanItsRim) {
  const TreeParams p = load_preset("maple");
  const Tree tree = generate_tree(p, 1);
  const CrownLight light(tree, p.leaves.aspect, leaf_card_fill(LeafShape::palmate), p.leaves.crossed);
  const std::vector<float> v = light.leaf_visibility(tree, p.leaves.aspect);
  ASSERT_EQ(v.size(), tree.leaves.count());
  // The leaves nearest the crown's centre axis at mid height against those at its top.
  float lo = 1e9f, hi = -1e9f;
  for (size_t i = 0; i < tree.skeleton.size(); ++i) {
    lo = std::min(lo, tree.skeleton.base[i].z);
    hi = std::max(hi, tree.skeleton.tip(i).z);
  }
  const Vec3 inside(0.0f, 0.0f, lo + 0.6f * (hi - lo));
  const Vec3 top(0.0f, 0.0f, hi + 1.0f);
  EXPECT_LT(light.visibility(inside), light.visibility(top) - 0.05f);
  EXPECT_NEAR(light.visibility(top), 1.0f, 0.02f);
  for (float x : v) {
    EXPECT_GE(x, 0.0f);
    EXPECT_LE(x, 1.0f);
  }
  // Sun leaves lighter than shade leaves; autumn changes broadleaves, not conifers.
  std::vector<float> sunny(tree.leaves.count(), 1.0f), shady(tree.leaves.count(), 0.1f);
  const auto a = leaf_colors(tree, sunny, p.leaves.color, LeafShape::palmate, LeafSeason::summer);
  const auto b = leaf_colors(tree, shady, p.leaves.color, LeafShape::palmate, LeafSeason::summer);
  const auto fall = leaf_colors(tree, sunny, p.leaves.color, LeafShape::palmate, LeafSeason::autumn);
  const auto pine = leaf_colors(tree, sunny, p.leaves.color, LeafShape::long_needles, LeafSeason::autumn);
  double la = 0, lb = 0, red = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    la += a[i].y;
    lb += b[i].y;
    red += fall[i].x - a[i].x;
    EXPECT_EQ(pine[i], a[i]);
  }
  EXPECT_GT(la, 1.2 * lb);
  EXPECT_GT(red / static_cast<double>(a.size()), 0.15);
  // Same input, same answer (it runs in parallel).
  EXPECT_EQ(light.leaf_visibility(tree, p.leaves.aspect), CrownLight(tree, p.leaves.aspect, leaf_card_fill(LeafShape::palmate), false).leaf_visibility(tree, p.leaves.aspect));
}
