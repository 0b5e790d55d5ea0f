// Card textures of level 2 (render/lod_bake.h), through the public Renderer API only.
#include "treesway/render/lod_bake.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>


#include "treesway/core/error.h"

namespace treesway::render {
namespace {

// The leaves on a transparent background: no bark, ground, sky or shadows (what a card shows).
DrawOptions leaves_alone() {
  DrawOptions d;
  d.bark = false;
  d.ground = false;
  d.sky = false;
  d.shadows = false;
  d.transparent = true;
  return d;
}

/// Colour of partly covered pixels divided by their coverage (the resolve blended them with
/// the transparent black background), then spread into empty pixels from covered neighbours
/// (a few passes), so that texture filtering at the outline mixes in leaf colour, not black.
void unpremultiply_and_bleed(Image& img) {
  const int w = img.width, h = img.height;
  std::vector<uint8_t> known(size_t(w) * size_t(h), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.at(x, y);
      if (p[3] == 0) continue;
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::min(255, int(std::lround(255.0 * p[c] / p[3]))));
      known[size_t(y) * size_t(w) + size_t(x)] = 1;
    }
  for (int pass = 0; pass < 8; ++pass) {
    std::vector<uint8_t> next = known;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (known[size_t(y) * size_t(w) + size_t(x)]) continue;
        int sum[3] = {0, 0, 0}, n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= w || v >= h || !known[size_t(v) * size_t(w) + size_t(u)]) continue;
            const uint8_t* q = img.at(u, v);
            for (int c = 0; c < 3; ++c) sum[c] += q[c];
            ++n;
          }
        if (n == 0) continue;
        uint8_t* p = img.at(x, y);
        for (int c = 0; c < 3; ++c) p[c] = uint8_t(sum[c] / n);
        next[size_t(y) * size_t(w) + size_t(x)] = 1;
      }
    known.swap(next);
  }
}

/// Mean colour of what is drawn (the resolve premultiplied it by coverage), 0..255.
Vec3 mean_color(const Image& img) {
  double sum[3] = {0.0, 0.0, 0.0}, alpha = 0.0;
  for (size_t i = 0; i + 3 < img.pixels.size(); i += 4) {
    for (int c = 0; c < 3; ++c) sum[c] += img.pixels[i + size_t(c)];
    alpha += img.pixels[i + 3] / 255.0;
  }
  if (alpha <= 0.0) return Vec3(0.0f);
  return Vec3(float(sum[0] / alpha), float(sum[1] / alpha), float(sum[2] / alpha));
}

/// The leaf model of the full leaves in `look` (aspect clamped as the renderer's species are).
Mesh full_leaf_model(const SpeciesLook& look) {
  return build_leaf_model(std::clamp(look.leaf_aspect, 0.01f, 4.0f), look.crossed_leaves);
}

/// One tree, species 0, in a renderer of its own `side` pixels square without a shadow map,
/// for drawing its leaves alone (leaves_alone). The bark is one degenerate triangle, never
/// drawn: it is there because each level of a species needs a bark buffer.
class LeafView {
 public:
  LeafView(int side, const Tree& tree, const Mesh& leaf_model, const SpeciesLook& look, const Image* leaf_texture = nullptr)
      : renderer_(options(side, leaf_texture)) {
    renderer_.add_tree(renderer_.add_species(tree, bark_, leaf_model, look), Mat4(1.0f));
  }
  /// The species' `level` becomes `leaves` drawn with `leaf_model` in `look`, textured by
  /// `leaf_texture`.
  void set_level(DetailLevel level, const Leaves& leaves, const Mesh& leaf_model, const SpeciesLook& look,
                 const Image& leaf_texture) {
    renderer_.set_species_level(0, level, bark_, leaves, leaf_model, look, &leaf_texture);
  }
  Image draw(const Camera& cam, const DrawOptions& d) {
    renderer_.render(cam, d);
    return renderer_.read_pixels_rgba();
  }

 private:
  static RendererOptions options(int side, const Image* leaf_texture) {
    RendererOptions ro;
    ro.width = ro.height = side;
    ro.shadow_map_size = 0;
    if (leaf_texture) ro.leaf_texture = *leaf_texture;
    return ro;
  }
  static Mesh degenerate_bark() {
    Mesh m;
    m.vertices.assign(3, MeshVertex{Vec3(0.0f), Vec3(0.0f, 0.0f, 1.0f), Vec2(0.0f), 0u, 1.0f});
    m.indices = {0, 1, 2};
    return m;
  }

  Mesh bark_ = degenerate_bark();
  Renderer renderer_;
};

/// `leaves` on the skeleton of `tree` drawn alone in the default light (no shadows, no haze
/// to speak of) from two sides of the point `centre`, `extent` metres across; the mean colour.
Vec3 draw_mean(const Skeleton& sk, const Leaves& leaves, const Mesh& model, const SpeciesLook& look, const Image* texture,
               Vec3 centre, float extent) {
  Tree t;
  t.skeleton = sk;
  t.leaves = leaves;
  LeafView view(96, t, model, look, texture);
  const DrawOptions d = leaves_alone();
  Vec3 sum(0.0f);
  const Vec3 dirs[2] = {glm::normalize(Vec3(0.0f, -1.0f, 0.35f)), glm::normalize(Vec3(1.0f, 0.0f, 0.35f))};
  for (const Vec3& dir : dirs) {
    Camera cam;
    cam.target = centre;
    cam.eye = centre + dir * (3.0f * extent);
    cam.fov_deg = float(degrees(2.0 * std::atan(0.25)));
    cam.near_m = 0.5f * extent;
    cam.far_m = 6.0f * extent;
    sum += mean_color(view.draw(cam, d));
  }
  return 0.5f * sum;
}

/// The colour of `img` scaled per channel by want / got, within 0.5 .. 2; a channel that is
/// 1 or less (of 255) in either is left as it is (too dark to measure a ratio).
void scale_color(Image& img, Vec3 want, Vec3 got) {
  Vec3 gain(1.0f);
  for (int c = 0; c < 3; ++c)
    if (got[c] > 1.0f && want[c] > 1.0f) gain[c] = std::clamp(want[c] / got[c], 0.5f, 2.0f);
  for (size_t i = 0; i + 3 < img.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c)
      img.pixels[i + size_t(c)] = uint8_t(std::min(255, int(std::lround(float(img.pixels[i + size_t(c)]) * gain[c]))));
}

/// The texture's outline grown by `r` texels: alpha = the largest within a disc of radius r.
Image grow_alpha(const Image& in, int r) {
  if (r <= 0) return in;
  Image out = in;
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x) {
      int m = 0;
      for (int dy = -r; dy <= r && m < 255; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int u = x + dx, v = y + dy;
          if (dx * dx + dy * dy > r * r || u < 0 || v < 0 || u >= in.width || v >= in.height) continue;
          m = std::max(m, int(in.at(u, v)[3]));
        }
      out.at(x, y)[3] = uint8_t(m);
    }
  return out;
}

/// Covered pixels (alpha > 127) and the mean colour under them (un-premultiplied, 0..255).
struct Cover {
  size_t pixels = 0;
  Vec3 color{0.0f};
};
Cover cover(const Image& img) {
  Cover c;
  double sum[3] = {0.0, 0.0, 0.0}, alpha = 0.0;
  for (size_t i = 0; i + 3 < img.pixels.size(); i += 4) {
    if (img.pixels[i + 3] <= 127) continue;
    ++c.pixels;
    for (int k = 0; k < 3; ++k) sum[k] += img.pixels[i + size_t(k)];
    alpha += img.pixels[i + 3] / 255.0;
  }
  if (alpha > 0.0) c.color = Vec3(float(sum[0] / alpha), float(sum[1] / alpha), float(sum[2] / alpha));
  return c;
}

/// Mean |difference| per channel (0..1) of two images over the pixels either covers, both
/// composited over mid grey (tests/gl/lod_gltest.cpp measures the levels so).
double difference(const Image& a, const Image& b) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.pixels.size(); i += 4) {
    if (a.pixels[i + 3] == 0 && b.pixels[i + 3] == 0) continue;
    ++n;
    for (size_t c = 0; c < 3; ++c) {
      const double u = a.pixels[i + c] + 128.0 * (255 - a.pixels[i + 3]) / 255.0;
      const double v = b.pixels[i + c] + 128.0 * (255 - b.pixels[i + 3]) / 255.0;
      sum += std::abs(u - v) / 255.0;
    }
  }
  return n ? sum / (3.0 * double(n)) : 0.0;
}

/// The tree the way level 2 is seen where it takes over: switch_height_px[1] tall on the
/// reference screen, in a square of 1.3 x that, from the front (-y) and the side (+x),
/// default light without shadows (the full leaves' shadow pass cost more than the colour
/// pass, and both sides of the comparison drop it alike), transparent background, bark not
/// drawn. One renderer for the whole fit (its shaders, textures and crown light are made
/// once): the full leaves are the species' full level, each trial's cards its level 2, set
/// anew per trial, as add_scene sets them for the forest.
class SwitchView {
 public:
  SwitchView(const Tree& tree, const TreeLods& lods, const Mesh& full_model, const SpeciesLook& look) : lods_(lods) {
    const treesway::LodOptions& o = lods.options;
    h_ = std::max(tree_height(tree), 0.1f);
    const float px = o.switch_height_px[1];
    side_ = std::clamp(int(std::lround(1.3f * px / 4.0f)) * 4, 16, 1024);
    t_ = std::tan(0.5f * float(radians(double(o.fov_deg))));
    dist_ = h_ * float(o.screen_height_px) / (2.0f * t_ * px);
    view_.emplace(side_, tree, full_model, look);
  }
  /// Level 2 becomes `cards` drawn with `model` in `look`, textured by `texture`.
  void set_cards(const Leaves& cards, const Mesh& model, const SpeciesLook& look, const Image& texture) {
    view_->set_level(DetailLevel::lod2, cards, model, look, texture);
  }
  /// Both views at `level` (full or lod2).
  std::array<Image, 2> draw(DetailLevel level) {
    const treesway::LodOptions& o = lods_.options;
    DrawOptions d = leaves_alone();
    d.shadows = false;
    d.lod.pin = static_cast<int>(level);
    d.lod.impostors = false;
    std::array<Image, 2> out;
    const Vec3 dirs[2] = {Vec3(0.0f, -1.0f, 0.0f), Vec3(1.0f, 0.0f, 0.0f)};
    for (int k = 0; k < 2; ++k) {
      Camera cam;
      cam.fov_deg = float(degrees(2.0 * std::atan(double(t_) * side_ / o.screen_height_px)));
      cam.target = Vec3(0.0f, 0.0f, 0.5f * h_);
      cam.eye = cam.target + dirs[k] * dist_;
      cam.near_m = std::max(0.05f, dist_ - 2.0f * h_);
      cam.far_m = dist_ + 2.0f * h_;
      out[size_t(k)] = view_->draw(cam, d);
    }
    return out;
  }

 private:
  const TreeLods& lods_;
  std::optional<LeafView> view_;  // made once the side is known
  float h_ = 0.0f, t_ = 0.0f, dist_ = 0.0f;
  int side_ = 16;
};

}  // namespace

Image bake_card_texture(const Tree& tree, const TreeLods& lods, const SpeciesLook& look, const CardBakeOptions& options) {
  require_range(options.height, 8, 4096, "card texture height");
  require_range(options.fit_steps, 0, 32, "card texture fit_steps");
  require_range(options.fit_stride, 1, 32, "card texture fit_stride");
  const LodLevel& L = lods.levels[2];
  TREESWAY_CHECK(L.cards, "level 2 has no cards");
  if (lods.clusters.empty()) {  // a leafless tree: a fully transparent card
    Image empty(8, 8, 4);
    return empty;
  }
  const LodCluster& cl = lods.clusters[lods.template_cluster];
  const Skeleton& sk = tree.skeleton;
  const Leaves& lv = tree.leaves;

  // The template's leaves in a tree of their own: one upright segment, the card's frame
  // turned so that its +y (along) is world +z, its +x (across) world +x and its face normal
  // world -y, toward a camera on -y.
  const Quat to_world = glm::quat_cast(Mat3(Vec3(1.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, 1.0f), Vec3(0.0f, -1.0f, 0.0f)));
  const Quat card_inv = glm::conjugate(cl.rotation);
  Tree bake;
  bake.skeleton.resize(1);
  bake.skeleton.parent[0] = -1;
  bake.skeleton.branch[0] = 0;
  bake.skeleton.base[0] = Vec3(0.0f);
  bake.skeleton.rotation[0] = Quat(1.0f, 0.0f, 0.0f, 0.0f);
  bake.skeleton.length[0] = std::max(cl.length, 1e-3f);
  bake.skeleton.radius_base[0] = 1e-5f;
  bake.skeleton.radius_tip[0] = 1e-5f;
  Branch br;
  br.first_segment = 0;
  br.segment_count = 1;
  br.terminal = true;
  bake.skeleton.branches.push_back(br);
  bake.leaves.resize(cl.leaves.size());
  for (size_t k = 0; k < cl.leaves.size(); ++k) {
    const uint32_t l = cl.leaves[k];
    const auto s = size_t(lv.segment[l]);
    const Vec3 stalk = sk.base[s] + sk.rotation[s] * lv.position[l];
    bake.leaves.segment[k] = 0;
    bake.leaves.position[k] = to_world * (card_inv * (stalk - cl.origin));
    bake.leaves.rotation[k] = glm::normalize(to_world * card_inv * sk.rotation[s] * lv.rotation[l]);
    bake.leaves.size[k] = lv.size[l];
    bake.leaves.tint[k] = lv.tint[l];
    bake.leaves.phase[k] = lv.phase[l];
  }

  const int h = options.height;
  const int w = std::clamp(int(std::lround(float(h) * L.card_aspect / 4.0f)) * 4, 8, 4096);
  RendererOptions ro;
  ro.width = w;
  ro.height = h;
  ro.msaa_samples = options.msaa_samples;
  ro.shadow_map_size = 0;
  ro.texture_seed = options.texture_seed;
  Renderer r(ro);
  // Flat light: no sun (nor light through the blade, nor highlights), sky light 1 from every
  // side, no haze: the pixels are the leaves' colour times the cluster's own occlusion.
  Lighting& li = r.lighting();
  li.sun_color = Vec3(0.0f);
  li.sun_intensity = 0.0f;
  li.sky_zenith = li.sky_horizon = Vec3(1.0f);
  li.ground_color = Vec3(1.0f / 0.6f);  // the shader bounces 0.6 of the ground colour
  li.ambient = 1.0f;
  li.specular = 0.0f;
  li.translucency = 0.0f;
  li.fog_distance_m = 1e7f;
  const Mesh bark = build_bark_mesh(bake.skeleton);
  const Mesh model = full_leaf_model(look);
  const size_t species = r.add_species(bake, bark, model, look);
  r.add_tree(species, Mat4(1.0f));
  // A near-orthographic view: 1 degree, from far enough that the card's height fills it.
  Camera cam;
  cam.fov_deg = 1.0f;
  const float dist = 0.5f * cl.length / std::tan(0.5f * float(radians(1.0)));
  cam.target = Vec3(0.0f, 0.0f, 0.5f * cl.length);
  cam.eye = cam.target + Vec3(0.0f, -dist, 0.0f);
  const float depth = std::max(cl.length, cl.width) + 1.0f;
  cam.near_m = std::max(dist - depth, 1e-3f);
  cam.far_m = dist + depth;
  const DrawOptions d = leaves_alone();
  r.render(cam, d);
  Image img = r.read_pixels_rgba();
  unpremultiply_and_bleed(img);

  // The card lit as a card (two crossed quads) is not the cluster lit leaf by leaf: match
  // the colour. The template cluster's own leaves and its card, both in their place in the
  // tree and in the default light, from the front and from the side: the texture's colour
  // is scaled per channel by leaves / card (within 0.5 .. 2).
  const float extent = std::max(cl.length, cl.width);
  const Vec3 centre = cl.origin + cl.rotation * Vec3(0.0f, 0.5f * cl.length, 0.0f);
  Leaves members;
  members.resize(cl.leaves.size());
  double member_area = 0.0;
  for (size_t k = 0; k < cl.leaves.size(); ++k) {
    const uint32_t l = cl.leaves[k];
    members.segment[k] = lv.segment[l];
    members.position[k] = lv.position[l];
    members.rotation[k] = lv.rotation[l];
    members.size[k] = lv.size[l];
    members.tint[k] = lv.tint[l];
    members.phase[k] = lv.phase[l];
    member_area += double(lv.size[l]) * double(lv.size[l]) * double(look.leaf_aspect) * (look.crossed_leaves ? 2.0 : 1.0);
  }
  Leaves card;
  card.resize(1);
  const size_t ci = lods.template_cluster;
  card.segment[0] = L.leaves.segment[ci];
  card.position[0] = L.leaves.position[ci];
  card.rotation[0] = L.leaves.rotation[ci];
  card.size[0] = L.leaves.size[ci];
  card.tint[0] = L.leaves.tint[ci];
  card.phase[0] = L.leaves.phase[ci];
  SpeciesLook card_look = look;
  card_look.crossed_leaves = true;
  const double card_area = 2.0 * double(card.size[0]) * double(card.size[0]) * double(L.card_aspect);
  card_look.leaf_aspect = std::clamp(float(double(L.card_aspect) * member_area / std::max(card_area, 1e-12)), 0.01f, 4.0f);
  const Vec3 want = draw_mean(sk, members, full_leaf_model(look), look, nullptr, centre, extent);
  const Vec3 got = draw_mean(sk, card, L.leaf_model, card_look, &img, centre, extent);
  scale_color(img, want, got);
  if (options.fit_steps == 0) return img;

  // Fitted to the whole tree where level 2 takes over: one template on every card leaves
  // the crowns of sparse-leaved species (willow, maple) thin. The outline is grown by 0, 1,
  // ... fit_steps steps of height / 256 texels and each drawn as level 2 is seen where it
  // takes over (front and side); measured: the mean difference per channel from the full
  // leaves over the pixels either covers (both over mid grey) and the covered pixels over the
  // full leaves'. Kept is the step of least difference among those covering 0.8 .. 1.2, unless
  // that costs more than 5 % over the least difference of all steps (oak and birch: more
  // outline there adds more error than the gaps it fills), then that one. Its colour is then
  // scaled per channel so that the cards' mean under their pixels is the leaves'.
  SwitchView view(tree, lods, full_leaf_model(look), look);
  const std::array<Image, 2> full = view.draw(DetailLevel::full);
  const Cover want_front = cover(full[0]), want_side = cover(full[1]);
  const double want_px = double(want_front.pixels + want_side.pixels);
  if (want_px <= 0.0) return img;
  const Tree cards = L.leaf_tree(sk);
  const SpeciesLook look2 = lod_look(look, lods, 2);
  const int unit = std::max(1, int(std::lround(double(h) / 256.0)));
  struct Trial {
    double diff = 1e30;
    int step = -1;
    Vec3 color{0.0f};
  };
  Trial any, within;
  for (int step = 0; step <= options.fit_steps; step += options.fit_stride) {
    const Image grown = grow_alpha(img, step * unit);
    view.set_cards(cards.leaves, L.leaf_model, look2, grown);
    const std::array<Image, 2> drawn = view.draw(DetailLevel::lod2);
    const Cover f = cover(drawn[0]), sd = cover(drawn[1]);
    const double ratio = double(f.pixels + sd.pixels) / want_px;
    const Trial t{0.5 * (difference(full[0], drawn[0]) + difference(full[1], drawn[1])), step,
                  (f.color * float(f.pixels) + sd.color * float(sd.pixels)) / float(std::max<size_t>(f.pixels + sd.pixels, 1))};
    if (t.diff < any.diff) any = t;
    if (ratio >= 0.8 && ratio <= 1.2 && t.diff < within.diff) within = t;
  }
  const Trial& pick = within.step >= 0 && within.diff <= 1.05 * any.diff ? within : any;
  Image best = grow_alpha(img, pick.step * unit);
  const Vec3 want_color = (want_front.color * float(want_front.pixels) + want_side.color * float(want_side.pixels)) / float(want_px);
  scale_color(best, want_color, pick.color);
  return best;
}

SpeciesLook lod_look(const SpeciesLook& look, const TreeLods& lods, int level) {
  require_range(level, 0, kLodLevels - 1, "LOD level");
  SpeciesLook out = look;
  const LodLevel& L = lods.levels[size_t(level)];
  if (!L.cards) return out;
  // CrownLight counts size^2 x aspect x leaf_card_fill(shape) (x 2 crossed) per leaf: scale
  // the aspect so that the cards count the full leaves' area.
  const double full = lods.levels[0].leaf_area_m2, cards = L.leaf_area_m2;
  out.crossed_leaves = true;
  out.leaf_aspect = cards > 0.0 ? std::clamp(float(double(L.card_aspect) * full / cards), 0.01f, 4.0f) : L.card_aspect;
  return out;
}

}  // namespace treesway::render
