// Internal: the scene file's sections that are one struct each, as one table of rows of
// core/param_rows.h (key, member, range, unit, the docs' columns): [lod] (SceneLodDesc) and
// [[tree]] (SceneTreeDesc). The scene-file reader, the checks of values set from code
// (validate_lod, validate_tree_desc, both called by Scene) and the docs' tables
// (docs/scene-format.md, compared by tests/params_docs_test.cpp) all go through them, so they
// cannot drift apart. Defaults are the structs' member initialisers. The one check across
// keys (trunk_beyond >= branches_beyond) is check_lod_order, beside the rows, used by reader
// and validate_lod alike; [[tree]]'s species (`preset` / `file`), `seed` and `sway_lod` are
// rows without a member, read beside.
#pragma once

#include <string>
#include <vector>

#include "core/param_rows.h"
#include "treesway/sim/scene.h"

namespace treesway::sim {

const std::vector<config::ParamRow<SceneLodDesc>>& lod_rows();

/// InputError at `where` (its key set to the key to blame) unless trunk_beyond >=
/// branches_beyond.
void check_lod_order(const SceneLodDesc& l, SourceLocation where = {});

/// The [lod] section's table in docs/scene-format.md (Markdown with its header).
std::string lod_params_markdown();

const std::vector<config::ParamRow<SceneTreeDesc>>& tree_desc_rows();
/// InputError naming tree[index].KEY unless the tree's values lie in the ranges a file allows.
void validate_tree_desc(const SceneTreeDesc& t, size_t index);
/// The [[tree]] table's table in docs/scene-format.md.
std::string tree_desc_markdown();

}  // namespace treesway::sim
