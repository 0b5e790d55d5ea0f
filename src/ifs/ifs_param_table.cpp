#include "ifs/ifs_param_table.h"

namespace treesway::ifs {

const std::vector<config::ParamRow<IfsParams>>& ifs_top_rows() {
  using P = IfsParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {.key = "pattern", .member = {}, .kind = "name", .help = "branching pattern (above)", .default_text = "`\"monopodial\"`",
       .allowed_note = "`monopodial`, `sympodial`, `dichotomous`"},
      {"depth", &P::depth, 0, 8, "", "levels", "levels of recursion; 0 is a bare trunk"},
  };
  return rows;
}

const std::vector<config::ParamRow<TrunkParams>>& trunk_rows() {
  using P = TrunkParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"length", &P::length, 0.01, 200.0, "m", "",
       "trunk length, base to tip (for sympodial and dichotomous trees: the first shoot)"},
      {"length_variation", &P::length_variation, 0.0, 0.9, "", "fraction",
       "+- random change of the trunk length per seed"},
      {"radius", &P::radius, 0.0005, 10.0, "m", "",
       "trunk radius at its base (DBH is about 2 radius (1 - taper 1.3 / length))"},
      {"min_radius", &P::min_radius, 0.00005, 0.1, "m", "",
       "floor on every radius: the thickness of the terminal (current-year) shoots. Real shoots are 2-3 mm for "
       "broadleaves, 2-3 mm for spruce, 3 mm and more for pine; thinner tubes curl in a breeze (the presets set "
       "2-6 mm so that a steady 5 m/s wind bends no segment more than 15 degrees, docs/physics.md \"Real trees\")"},
      {"taper", &P::taper, 0.0, 0.99, "", "fraction, per level",
       "tip radius = base radius (1 - taper) along each branch"},
      {"taper_shape", &P::taper_shape, 0.2, 3.0, "", "exponent, per level",
       "stem form p: r(t) = R ((1 - taper) + taper (1 - t)^p), t = 0 at the branch base, 1 at its tip. 1 is the "
       "cone (linear taper); 0.5-0.7 the paraboloid-like form of real stems (Larson 1963; Kozak 1988), fuller above "
       "breast height, heavier and more flexible for the same DBH; > 1 a neiloid, thinning fast"},
      {"segments", &P::segments, 1.0, 64.0, "", "whole number, per level", "segments (cylinders) per branch", true},
      {"gravitropism", &P::gravitropism, -90.0, 90.0, "deg/m", "deg/m, per level",
       "bending toward +z per metre of growth; negative droops (the willow's whips: -70)"},
      {"wobble", &P::wobble_deg, 0.0, 45.0, "deg", "deg, per level", "random bend from one segment to the next"},
      {"phototropism", &P::phototropism, -90.0, 90.0, "deg/m", "",
       "bending away from the trunk's axis (outward) per metre"},
  };
  return rows;
}

const std::vector<config::ParamRow<ApexParams>>& apex_rows() {
  using P = ApexParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"angle", &P::angle_deg, 0.0, 180.0, "deg", "",
       "lean of the take-over shoot (sympodial) or of each fork (dichotomous)"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"divergence", &P::divergence_deg, -360.0, 360.0, "deg", "",
       "azimuth turn per level: 180 alternates sides (zig-zag), 90 turns each fork's plane (decussate)"},
      {"divergence_variation", &P::divergence_variation_deg, 0.0, 180.0, "deg"},
      {"length_scale", &P::length_scale, 0.0001, 10.0, "", "ratio", "", false, nullptr, "contraction: < 1"},
      {"length_variation", &P::length_variation, 0.0, 1.0, "", "ratio"},
      {"radius_scale", &P::radius_scale, 0.0001, 10.0, "", "ratio", "", false, nullptr, "contraction: < 1"},
      {"radius_variation", &P::radius_variation, 0.0, 1.0, "", "ratio"},
  };
  return rows;
}

const std::vector<config::ParamRow<MapGroup>>& map_rows() {
  using P = MapGroup;
  // Scales may be given >= 1 so that the contraction check, not a range error, explains why
  // such a map cannot be part of an IFS.
  static const std::vector<config::ParamRow<P>> rows = {
      {.key = "name", .member = {}, .kind = "string", .help = "named in error messages", .default_text = "`\"maps[i]\"`",
       .allowed_note = "any"},
      {.key = "levels", .member = {}, .kind = "[first, last] whole numbers",
       .help = "parent levels this group applies to (0 = trunk)", .default_text = "all levels",
       .allowed_note = "0 .. 255, first <= last"},
      {"nodes", &P::nodes, 1, 1000, "", "integer", "positions along the parent"},
      {"per_node", &P::per_node, 1, 64, "", "integer", "branches at each position"},
      {"attach", &P::attach, 0.0, 1.0, "", "fraction, [first, last]", "where along the parent (0 base, 1 tip)"},
      {"attach_variation", &P::attach_variation, 0.0, 1.0, "", "fraction"},
      {"angle", &P::angle_deg, 0.0, 180.0, "deg", "deg, [first, last]",
       "branching angle from the parent's axis (> 90 points down)"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"divergence", &P::divergence_deg, -360.0, 360.0, "deg", "",
       "azimuth step between nodes (137.5 = golden angle, spiral phyllotaxis; 0 = flat spray)"},
      {"divergence_variation", &P::divergence_variation_deg, 0.0, 180.0, "deg"},
      {"roll", &P::roll_deg, -360.0, 360.0, "deg", "", "turn of the child about its own axis"},
      {"roll_variation", &P::roll_variation_deg, 0.0, 180.0, "deg"},
      {"length_scale", &P::length_scale, 0.0001, 10.0, "", "ratio, [first, last]", "child length / parent length",
       false, nullptr, "contraction: < 1"},
      {"length_variation", &P::length_variation, 0.0, 1.0, "", "ratio"},
      {"radius_scale", &P::radius_scale, 0.0001, 10.0, "", "ratio, [first, last]",
       "child base radius / parent radius at the attach point", false, nullptr, "contraction: < 1"},
      {"radius_variation", &P::radius_variation, 0.0, 1.0, "", "ratio"},
      {"gravitropism", &P::gravitropism, -90.0, 90.0, "deg/m", "",
       "bending of the branches this group makes (toward +z; negative droops): the willow's limbs rise (+3) while "
       "its whips hang (-70)",
       false, "the `[trunk]` per-level value"},
  };
  return rows;
}

}  // namespace treesway::ifs
