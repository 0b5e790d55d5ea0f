// Internal: the keys of the tree file's [leaves], [shoots] and [wood] sections (and the
// TreeParams keys of the top level and of [trunk]) as one table each, read by the tree file
// reader (src/tree/tree_params.cpp), checked from code by validate(TreeParams) /
// validate(WoodParams) and written as the docs' tables (docs/tree-format.md, compared by
// tests/params_docs_test.cpp), so they cannot drift apart (the IFS sections:
// src/ifs/ifs_param_table.h). The choice keys (trunk.bark, leaves.shape, leaves.season) and
// the names are rows without a member, read beside them.
#pragma once

#include <string>
#include <vector>

#include "core/param_rows.h"
#include "treesway/tree/tree_params.h"
#include "treesway/tree/wood.h"

namespace treesway {

/// `name` and `description` (read beside).
const std::vector<config::ParamRow<TreeParams>>& tree_top_rows();
/// The [trunk] keys that are TreeParams': `bark_color`, `bark` (read beside).
const std::vector<config::ParamRow<TreeParams>>& tree_trunk_rows();
const std::vector<config::ParamRow<LeafParams>>& leaf_rows();
const std::vector<config::ParamRow<ShootParams>>& shoot_rows();
const std::vector<config::ParamRow<WoodParams>>& wood_rows();

/// The docs' table of one section of a tree file (Markdown with its header): "top" (the top
/// level), "trunk", "maps", "apex", "leaves", "shoots" or "wood".
std::string tree_section_markdown(const std::string& section);

}  // namespace treesway
