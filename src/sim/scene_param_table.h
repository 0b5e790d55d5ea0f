// Internal: the scene file's sections that are one struct each, as one table of rows of
// core/param_rows.h (key, member, range, unit, the docs' columns): [lod] (SceneLodDesc) and
// [[tree]] (SceneTreeDesc), and [forest] / [[forest.species]] (SceneForestDesc /
// ForestSpeciesDesc, file-only: load_scene_file expands them into SceneTreeDescs). The scene-file reader, the checks of values set from code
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

/// A scene file's [forest]: rows x columns trees on a jittered grid (docs/scene-format.md).
/// Only a file sets it; load_scene_file expands it into SceneTreeDescs, which Scene checks.
struct SceneForestDesc {
  int rows = 4, columns = 4;
  double spacing_m = 8.0;
  double jitter = 0.5;  ///< random offset, as a fraction of a cell
  Vec3 origin{0.0f};
  uint64_t seed = 1;  ///< read beside the rows (0 .. INT_MAX from a file)
  int variants = 3;
  bool random_yaw = true;
  SwayLod sway_lod = SwayLod::automatic;  ///< read beside the rows
};

/// One [[forest.species]] entry of a mixed forest.
struct ForestSpeciesDesc {
  double weight = 1.0;  ///< share of the trees drawn of this species
  int variants = 3;     ///< the reader starts it at the forest's `variants`
  SwayLod sway_lod = SwayLod::automatic;  ///< the reader starts it at the forest's
};

const std::vector<config::ParamRow<SceneForestDesc>>& forest_rows();
const std::vector<config::ParamRow<ForestSpeciesDesc>>& forest_species_rows();
/// The [forest] and [[forest.species]] tables in docs/scene-format.md.
std::string forest_markdown();
std::string forest_species_markdown();

}  // namespace treesway::sim
