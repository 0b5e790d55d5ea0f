// Internal: the keys of the tree file's [leaves], [shoots] and [wood] sections as one table
// each, read by the tree file reader (src/tree/tree_params.cpp) and checked from code by
// validate(TreeParams) / validate(WoodParams), so the two cannot drift apart (the IFS
// sections: src/ifs/ifs_param_table.h). The choice keys (leaves.shape, leaves.season) are
// read beside them.
#pragma once

#include <vector>

#include "core/param_rows.h"
#include "treesway/tree/tree_params.h"
#include "treesway/tree/wood.h"

namespace treesway {

const std::vector<config::ParamRow<LeafParams>>& leaf_rows();
const std::vector<config::ParamRow<ShootParams>>& shoot_rows();
const std::vector<config::ParamRow<WoodParams>>& wood_rows();

}  // namespace treesway
