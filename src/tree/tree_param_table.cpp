#include "tree/tree_param_table.h"

#include "treesway/ifs/ifs.h"

namespace treesway {

const std::vector<config::ParamRow<LeafParams>>& leaf_rows() {
  using P = LeafParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"count", &P::count, 0, 10000},
      {"density", &P::density, 0.0, 10000.0, "1/m"},
      {"start", &P::start, 0.0, 1.0},
      {"size", &P::size, 0.001, 2.0, "m"},
      {"size_variation", &P::size_variation, 0.0, 0.9},
      {"aspect", &P::aspect, 0.01, 4.0},
      {"areal_density", &P::areal_density, 0.0, 5.0, "kg/m^2"},
      {"crossed", &P::crossed, 0, 1},
      {"angle", &P::angle_deg, 0.0, 180.0, "deg"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"phyllotaxis", &P::phyllotaxis_deg, -360.0, 360.0, "deg"},
      {"twist_variation", &P::twist_variation_deg, 0.0, 180.0, "deg"},
      {"tint_variation", &P::tint_variation, 0.0, 1.0},
      {"color", &P::color, 0.0, 1.0},
      {"max_radius", &P::max_radius, 0.0, 0.5, "m"},
      {"pipe_ratio", &P::pipe_ratio, 0.0, 10.0, "m^2/cm^2"},
  };
  return rows;
}

const std::vector<config::ParamRow<ShootParams>>& shoot_rows() {
  using P = ShootParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"spacing", &P::spacing, 0.0, 10.0, "m"},
      {"length", &P::length, 0.001, 2.0, "m"},
      {"length_variation", &P::length_variation, 0.0, 0.9},
      {"angle", &P::angle_deg, 0.0, 180.0, "deg"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"divergence", &P::divergence_deg, -360.0, 360.0, "deg"},
      {"gravitropism", &P::gravitropism_deg, -180.0, 180.0, "deg"},
      {"leaves", &P::leaves, 1, 100},
      {"leaf_spread", &P::leaf_spread_deg, 0.0, 180.0, "deg"},
  };
  return rows;
}

const std::vector<config::ParamRow<WoodParams>>& wood_rows() {
  using P = WoodParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"youngs_modulus", &P::youngs_modulus, 1.0e6, 1.0e12, "Pa"},
      {"density", &P::density, 1.0, 5000.0, "kg/m^3"},
      {"damping_ratio", &P::damping_ratio, 0.0, 2.0},
      {"root_stiffness", &P::root_stiffness, 0.0, 1.0e12, "N m/rad"},
  };
  return rows;
}

void validate(const WoodParams& w) { config::check_rows(w, wood_rows(), "wood."); }

void validate(const TreeParams& p) {
  ifs::validate(p.ifs);
  config::check_rows(p.leaves, leaf_rows(), "leaves.");
  config::check_rows(p.shoots, shoot_rows(), "shoots.");
  validate(p.wood);
  for (int k = 0; k < 3; ++k) require_range(p.bark_color[k], 0.0, 1.0, "trunk.bark_color");
}

}  // namespace treesway
