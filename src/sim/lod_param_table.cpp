#include "sim/lod_param_table.h"

namespace treesway::sim {

const std::vector<config::ParamRow<SceneLodDesc>>& lod_rows() {
  using P = SceneLodDesc;
  static const std::vector<config::ParamRow<P>> rows = {
      {"branches_beyond", &P::branches_beyond_m, 0.0, 1e7, "m", "",
       "beyond this, the trunk and first-order branches only (`branches`)"},
      {"trunk_beyond", &P::trunk_beyond_m, 0.0, 1e7, "m", "", "beyond this, the trunk alone (`trunk`)", false, nullptr,
       ">= branches_beyond"},
      {"hysteresis", &P::hysteresis_m, 0.0, 1e6, "m", "",
       "a tree turns coarser only beyond distance + hysteresis, finer only within distance - hysteresis"},
      {"blend_time", &P::blend_s, 0.0, 60.0, "s", "",
       "dropped levels fade out over this simulated time (0: at once)"},
      {"branches_wind_lattice", &P::branches_wind_lattice, 2, 16, "", "", "wind lattice points per axis at `branches`",
       false, nullptr, "capped by `[sim] wind_lattice`"},
      {"trunk_wind_lattice", &P::trunk_wind_lattice, 2, 16, "", "", "wind lattice points per axis at `trunk`", false,
       nullptr, "capped by `[sim] wind_lattice`"},
  };
  return rows;
}

void check_lod_order(const SceneLodDesc& l, SourceLocation where) {
  if (l.trunk_beyond_m < l.branches_beyond_m)
    throw InputError(where, "trunk_beyond (" + config::short_number(l.trunk_beyond_m) +
                                " m) is nearer than branches_beyond (" + config::short_number(l.branches_beyond_m) +
                                " m); allowed: trunk_beyond >= branches_beyond");
}

std::string lod_params_markdown() { return config::rows_markdown_header() + config::rows_markdown(lod_rows()); }

}  // namespace treesway::sim
