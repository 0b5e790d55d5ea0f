// Internal: the one table of the scene file's [lod] keys (SceneLodDesc), rows of
// core/param_rows.h (key, member, range, unit, the docs' columns). The scene-file reader,
// validate_lod (values set from code) and the docs' table (docs/scene-format.md, compared by
// tests/params_docs_test.cpp) all go through it, so they cannot drift apart. Defaults are
// SceneLodDesc's member initialisers. The one check across keys (trunk_beyond >=
// branches_beyond) is check_lod_order, beside the rows, used by reader and validate_lod alike.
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

}  // namespace treesway::sim
