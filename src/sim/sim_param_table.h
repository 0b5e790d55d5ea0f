// Internal: the one table of the [sim] keys (SimParams). Each row names the key, the member it
// sets, its unit, allowed range and meaning; the scene-file reader (scene.cpp), the check of
// values set from code (validate_sim_params) and the docs' table (docs/scene-format.md,
// compared by tests/params_docs_test.cpp) all go through it, so they cannot drift apart.
// Defaults are SimParams' member initialisers.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "treesway/sim/sim_params.h"

namespace treesway::sim {

struct SimParamInfo {
  const char* key;  ///< [sim] key in a scene file
  std::variant<double SimParams::*, int SimParams::*, bool SimParams::*> member;
  const char* unit;  ///< "" when dimensionless
  /// Allowed [lo, hi]. `positive`: lo is the tiny stand-in for "above 0", shown as (0, hi].
  double lo, hi;
  bool positive;
  const char* help;  ///< the docs' "meaning" column (Markdown)
};

/// Every numeric and boolean key, in the order the reader reads them (after `solver`).
const std::vector<SimParamInfo>& sim_param_table();

/// The [sim] section's table in docs/scene-format.md (Markdown, `solver` first).
std::string sim_params_markdown();

}  // namespace treesway::sim
