#include "ifs/ifs_param_table.h"

namespace treesway::ifs {

const std::vector<config::ParamRow<TrunkParams>>& trunk_rows() {
  using P = TrunkParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"length", &P::length, 0.01, 200.0, "m"},
      {"length_variation", &P::length_variation, 0.0, 0.9},
      {"radius", &P::radius, 0.0005, 10.0, "m"},
      {"min_radius", &P::min_radius, 0.00005, 0.1, "m"},
      {"taper", &P::taper, 0.0, 0.99},
      {"taper_shape", &P::taper_shape, 0.2, 3.0},
      {"segments", &P::segments, 1.0, 64.0, "", true},
      {"gravitropism", &P::gravitropism, -90.0, 90.0, "deg/m"},
      {"wobble", &P::wobble_deg, 0.0, 45.0, "deg"},
      {"phototropism", &P::phototropism, -90.0, 90.0, "deg/m"},
  };
  return rows;
}

const std::vector<config::ParamRow<ApexParams>>& apex_rows() {
  using P = ApexParams;
  static const std::vector<config::ParamRow<P>> rows = {
      {"angle", &P::angle_deg, 0.0, 180.0, "deg"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"divergence", &P::divergence_deg, -360.0, 360.0, "deg"},
      {"divergence_variation", &P::divergence_variation_deg, 0.0, 180.0, "deg"},
      {"length_scale", &P::length_scale, 0.0001, 10.0},
      {"length_variation", &P::length_variation, 0.0, 1.0},
      {"radius_scale", &P::radius_scale, 0.0001, 10.0},
      {"radius_variation", &P::radius_variation, 0.0, 1.0},
  };
  return rows;
}

const std::vector<config::ParamRow<MapGroup>>& map_rows() {
  using P = MapGroup;
  // Scales may be given >= 1 so that the contraction check, not a range error, explains why
  // such a map cannot be part of an IFS.
  static const std::vector<config::ParamRow<P>> rows = {
      {"nodes", &P::nodes, 1, 1000},
      {"per_node", &P::per_node, 1, 64},
      {"attach", &P::attach, 0.0, 1.0},
      {"attach_variation", &P::attach_variation, 0.0, 1.0},
      {"angle", &P::angle_deg, 0.0, 180.0, "deg"},
      {"angle_variation", &P::angle_variation_deg, 0.0, 90.0, "deg"},
      {"divergence", &P::divergence_deg, -360.0, 360.0, "deg"},
      {"divergence_variation", &P::divergence_variation_deg, 0.0, 180.0, "deg"},
      {"roll", &P::roll_deg, -360.0, 360.0, "deg"},
      {"roll_variation", &P::roll_variation_deg, 0.0, 180.0, "deg"},
      {"length_scale", &P::length_scale, 0.0001, 10.0},
      {"length_variation", &P::length_variation, 0.0, 1.0},
      {"radius_scale", &P::radius_scale, 0.0001, 10.0},
      {"radius_variation", &P::radius_variation, 0.0, 1.0},
      {"gravitropism", &P::gravitropism, -90.0, 90.0, "deg/m"},
  };
  return rows;
}

}  // namespace treesway::ifs
