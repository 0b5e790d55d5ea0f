// Tree description files (docs/tree-format.md) and the presets compiled into the library.
#include "treesway/tree/tree_params.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/config.h"
#include "tree/embedded_presets.h"

namespace treesway {
namespace {

/// A per-level pair [trunk, deepest level] (or one number for both) of whole numbers.
Vec2 whole_range(config::Table& t, const std::string& key, Vec2 fallback, int lo, int hi) {
  const Vec2 v = t.range(key, fallback, lo, hi);
  for (int k = 0; k < 2; ++k)
    if (v[k] != std::floor(v[k])) throw InputError(t.where(key), "must be a whole number or two whole numbers");
  return v;
}

void read_trunk(config::Table& t, ifs::TrunkParams& p, Vec3& bark_color, BarkPattern& bark) {
  p.length = float(t.number("length", p.length, 0.01, 200.0, "m"));
  p.length_variation = float(t.number("length_variation", p.length_variation, 0.0, 0.9));
  p.radius = float(t.number("radius", p.radius, 0.0005, 10.0, "m"));
  p.min_radius = float(t.number("min_radius", p.min_radius, 0.00005, 0.1, "m"));
  p.taper = t.range("taper", p.taper, 0.0, 0.99);
  p.taper_shape = t.range("taper_shape", p.taper_shape, 0.2, 3.0);
  p.segments = whole_range(t, "segments", p.segments, 1, 64);
  p.gravitropism = t.range("gravitropism", p.gravitropism, -90.0, 90.0, "deg/m");
  p.wobble_deg = t.range("wobble", p.wobble_deg, 0.0, 45.0, "deg");
  p.phototropism = float(t.number("phototropism", p.phototropism, -90.0, 90.0, "deg/m"));
  bark_color = t.vec3("bark_color", bark_color, 0.0, 1.0);
  bark = parse_bark_pattern(t.choice("bark", to_string(bark), {"auto", "furrowed", "plated", "birch", "ridged", "scaly", "smooth"}));
  t.finish();
}

void read_apex(config::Table& t, ifs::ApexParams& a) {
  a.where = t.where("angle");
  a.where.key = "apex";
  a.angle_deg = float(t.number("angle", a.angle_deg, 0.0, 180.0, "deg"));
  a.angle_variation_deg = float(t.number("angle_variation", a.angle_variation_deg, 0.0, 90.0, "deg"));
  a.divergence_deg = float(t.number("divergence", a.divergence_deg, -360.0, 360.0, "deg"));
  a.divergence_variation_deg = float(t.number("divergence_variation", a.divergence_variation_deg, 0.0, 180.0, "deg"));
  a.length_scale = float(t.number("length_scale", a.length_scale, 0.0001, 10.0));
  a.length_variation = float(t.number("length_variation", a.length_variation, 0.0, 1.0));
  a.radius_scale = float(t.number("radius_scale", a.radius_scale, 0.0001, 10.0));
  a.radius_variation = float(t.number("radius_variation", a.radius_variation, 0.0, 1.0));
  t.finish();
}

void read_map(config::Table& t, size_t index, ifs::MapGroup& g) {
  g.where = t.where("name");
  g.where.key = "maps[" + std::to_string(index) + "]";
  g.name = t.string("name", "maps[" + std::to_string(index) + "]");
  g.nodes = t.integer("nodes", g.nodes, 1, 1000);
  g.per_node = t.integer("per_node", g.per_node, 1, 64);
  const Vec2 lv = whole_range(t, "levels", Vec2(0.0f, 255.0f), 0, 255);
  if (lv[1] < lv[0]) throw InputError(t.where("levels"), "must be [first, last] with first <= last");
  g.level_min = int(lv[0]);
  g.level_max = int(lv[1]);
  g.attach = t.range("attach", g.attach, 0.0, 1.0);
  g.attach_variation = float(t.number("attach_variation", g.attach_variation, 0.0, 1.0));
  g.angle_deg = t.range("angle", g.angle_deg, 0.0, 180.0, "deg");
  g.angle_variation_deg = float(t.number("angle_variation", g.angle_variation_deg, 0.0, 90.0, "deg"));
  g.divergence_deg = float(t.number("divergence", g.divergence_deg, -360.0, 360.0, "deg"));
  g.divergence_variation_deg = float(t.number("divergence_variation", g.divergence_variation_deg, 0.0, 180.0, "deg"));
  g.roll_deg = float(t.number("roll", g.roll_deg, -360.0, 360.0, "deg"));
  g.roll_variation_deg = float(t.number("roll_variation", g.roll_variation_deg, 0.0, 180.0, "deg"));
  // Scales may be given >= 1 so that the contraction check, not a range error, explains why
  // such a map cannot be part of an IFS.
  g.length_scale = t.range("length_scale", g.length_scale, 0.0001, 10.0);
  g.length_variation = float(t.number("length_variation", g.length_variation, 0.0, 1.0));
  g.radius_scale = t.range("radius_scale", g.radius_scale, 0.0001, 10.0);
  g.radius_variation = float(t.number("radius_variation", g.radius_variation, 0.0, 1.0));
  g.own_gravitropism = t.has("gravitropism");
  g.gravitropism = float(t.number("gravitropism", g.gravitropism, -90.0, 90.0, "deg/m"));
  t.finish();
}

void read_leaves(config::Table& t, LeafParams& l) {
  l.count = t.integer("count", l.count, 0, 10000);
  l.density = float(t.number("density", l.density, 0.0, 10000.0, "1/m"));
  l.start = float(t.number("start", l.start, 0.0, 1.0));
  l.size = float(t.number("size", l.size, 0.001, 2.0, "m"));
  l.size_variation = float(t.number("size_variation", l.size_variation, 0.0, 0.9));
  l.aspect = float(t.number("aspect", l.aspect, 0.01, 4.0));
  l.areal_density = float(t.number("areal_density", l.areal_density, 0.0, 5.0, "kg/m^2"));
  l.crossed = t.boolean("crossed", l.crossed);
  l.angle_deg = float(t.number("angle", l.angle_deg, 0.0, 180.0, "deg"));
  l.angle_variation_deg = float(t.number("angle_variation", l.angle_variation_deg, 0.0, 90.0, "deg"));
  l.phyllotaxis_deg = float(t.number("phyllotaxis", l.phyllotaxis_deg, -360.0, 360.0, "deg"));
  l.twist_variation_deg = float(t.number("twist_variation", l.twist_variation_deg, 0.0, 180.0, "deg"));
  l.tint_variation = float(t.number("tint_variation", l.tint_variation, 0.0, 1.0));
  l.color = t.vec3("color", l.color, 0.0, 1.0);
  l.shape = parse_leaf_shape(
      t.choice("shape", to_string(l.shape), {"auto", "ovate", "lobed", "palmate", "lanceolate", "needles", "long_needles"}));
  l.season = parse_leaf_season(t.choice("season", to_string(l.season), {"summer", "autumn"}));
  l.max_radius = float(t.number("max_radius", l.max_radius, 0.0, 0.5, "m"));
  l.pipe_ratio = float(t.number("pipe_ratio", l.pipe_ratio, 0.0, 10.0, "m^2/cm^2"));
  t.finish();
}

void read_shoots(config::Table& t, ShootParams& s) {
  s.spacing = float(t.number("spacing", s.spacing, 0.0, 10.0, "m"));
  s.length = float(t.number("length", s.length, 0.001, 2.0, "m"));
  s.length_variation = float(t.number("length_variation", s.length_variation, 0.0, 0.9));
  s.angle_deg = float(t.number("angle", s.angle_deg, 0.0, 180.0, "deg"));
  s.angle_variation_deg = float(t.number("angle_variation", s.angle_variation_deg, 0.0, 90.0, "deg"));
  s.divergence_deg = float(t.number("divergence", s.divergence_deg, -360.0, 360.0, "deg"));
  s.gravitropism_deg = float(t.number("gravitropism", s.gravitropism_deg, -180.0, 180.0, "deg"));
  s.leaves = t.integer("leaves", s.leaves, 1, 100);
  s.leaf_spread_deg = float(t.number("leaf_spread", s.leaf_spread_deg, 0.0, 180.0, "deg"));
  t.finish();
}

void read_wood(config::Table& t, WoodParams& w) {
  w.youngs_modulus = t.number("youngs_modulus", w.youngs_modulus, 1.0e6, 1.0e12, "Pa");
  w.density = t.number("density", w.density, 1.0, 5000.0, "kg/m^3");
  w.damping_ratio = t.number("damping_ratio", w.damping_ratio, 0.0, 2.0);
  w.root_stiffness = t.number("root_stiffness", w.root_stiffness, 0.0, 1.0e12, "N m/rad");
  t.finish();
}

}  // namespace

TreeParams parse_tree_params(const std::string& text, const std::string& source_name) {
  const toml::table root_table = config::parse(text, source_name);
  config::Table root(root_table, source_name, "");
  TreeParams p;
  p.name = root.string("name", std::filesystem::path(source_name).stem().string());
  p.description = root.string("description", "");
  const std::string pattern = root.choice("pattern", "monopodial", {"monopodial", "sympodial", "dichotomous"});
  p.ifs.pattern = pattern == "sympodial"     ? ifs::Pattern::sympodial
                  : pattern == "dichotomous" ? ifs::Pattern::dichotomous
                                             : ifs::Pattern::monopodial;
  p.ifs.depth = root.integer("depth", p.ifs.depth, 0, 8);
  if (auto t = root.table("trunk")) read_trunk(*t, p.ifs.trunk, p.bark_color, p.bark);
  p.ifs.apex.where = root.where("apex");
  if (auto t = root.table("apex")) read_apex(*t, p.ifs.apex);
  auto maps = root.tables("maps");
  for (size_t i = 0; i < maps.size(); ++i) {
    p.ifs.maps.emplace_back();
    read_map(maps[i], i, p.ifs.maps.back());
  }
  if (auto t = root.table("leaves")) read_leaves(*t, p.leaves);
  if (auto t = root.table("shoots")) read_shoots(*t, p.shoots);
  if (auto t = root.table("wood")) read_wood(*t, p.wood);
  root.finish();
  ifs::check_contraction(p.ifs);
  return p;
}

TreeParams load_tree_file(const std::string& path, size_t max_file_bytes) {
  return parse_tree_params(config::read_input_file(path, max_file_bytes, "tree file"), path);
}

static std::string preset_names() {
  std::string s;
  for (const detail::EmbeddedPreset* e = detail::kEmbeddedPresets; e->name; ++e) s += (s.empty() ? "" : ", ") + std::string(e->name);
  return s;
}

static std::string preset_path(const std::string& name) {
  // The copy users can edit: the installed file when there is one, else the source tree's.
  std::error_code ec;
  for (const char* dir : {TREESWAY_INSTALLED_PRESET_DIR, TREESWAY_PRESET_DIR}) {
    const std::filesystem::path f = std::filesystem::path(dir) / (name + ".toml");
    if (std::filesystem::exists(f, ec)) return f.string();
  }
  return "presets/" + name + ".toml";
}

std::vector<PresetInfo> list_presets() {
  std::vector<PresetInfo> out;
  for (const detail::EmbeddedPreset* e = detail::kEmbeddedPresets; e->name; ++e) {
    const TreeParams p = parse_tree_params(e->text, std::string("presets/") + e->name + ".toml");
    out.push_back({e->name, p.description, preset_path(e->name)});
  }
  return out;
}

TreeParams load_preset(const std::string& name) {
  for (const detail::EmbeddedPreset* e = detail::kEmbeddedPresets; e->name; ++e)
    if (name == e->name) return parse_tree_params(e->text, std::string("presets/") + e->name + ".toml");
  throw InputError(SourceLocation{"", 0, "--preset"},
                   "unknown preset '" + name + "' (known: " + preset_names() + "; see 'treesway presets')");
}

}  // namespace treesway
