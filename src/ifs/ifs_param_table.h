// Internal: the keys of the tree file's IFS sections (the top level's `pattern` and `depth`,
// [trunk], [apex], [[maps]]) as one table each, read by the tree file reader
// (src/tree/tree_params.cpp), checked from code by validate(IfsParams) and written as the
// docs' tables (docs/tree-format.md, through tree_section_markdown), so they cannot drift
// apart. Keys that are not plain values (`pattern`, a map's `name` and `levels`) are rows
// without a member, read beside them; the trunk's bark keys belong to TreeParams
// (src/tree/tree_param_table.h).
#pragma once

#include <vector>

#include "core/param_rows.h"
#include "treesway/ifs/ifs.h"

namespace treesway::ifs {

/// The top level's IFS keys: `pattern` (read beside), `depth`.
const std::vector<config::ParamRow<IfsParams>>& ifs_top_rows();
const std::vector<config::ParamRow<TrunkParams>>& trunk_rows();
const std::vector<config::ParamRow<ApexParams>>& apex_rows();
/// `name` and `levels` (two whole numbers read into level_min / level_max) are read beside.
const std::vector<config::ParamRow<MapGroup>>& map_rows();

}  // namespace treesway::ifs
