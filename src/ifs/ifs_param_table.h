// Internal: the keys of the tree file's IFS sections ([trunk], [apex], [[maps]]) as one table
// each, read by the tree file reader (src/tree/tree_params.cpp) and checked from code by
// validate(IfsParams), so the two cannot drift apart. Keys that are not plain values (a map's
// `name` and `levels`, the trunk's bark keys) are handled beside them.
#pragma once

#include <vector>

#include "core/param_rows.h"
#include "treesway/ifs/ifs.h"

namespace treesway::ifs {

const std::vector<config::ParamRow<TrunkParams>>& trunk_rows();
const std::vector<config::ParamRow<ApexParams>>& apex_rows();
/// Without `levels` (two whole numbers read into level_min / level_max).
const std::vector<config::ParamRow<MapGroup>>& map_rows();

}  // namespace treesway::ifs
