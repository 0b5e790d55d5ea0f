// Internal: reading a [wind] table of a scene or wind file (docs/wind-format.md). Every key
// is validated (type, unit, range) and unknown keys are rejected with file:line.
#pragma once

#include "core/config.h"
#include "treesway/core/limits.h"
#include "treesway/wind/wind_params.h"

namespace treesway {

/// Reads the keys of `t` (a [wind] table) over the defaults, applies `beaufort = N` first
/// when given, validates the combination and calls t.finish(). Errors: InputError with
/// file:line and key.
WindParams parse_wind_table(config::Table& t);

/// Parses a TOML file holding a [wind] table (other top-level tables are ignored so that a
/// scene file can be read for its wind alone).
WindParams load_wind_file(const std::string& path, size_t max_file_bytes = Limits{}.max_file_bytes);

}  // namespace treesway
