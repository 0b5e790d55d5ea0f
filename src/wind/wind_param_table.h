// Internal: the one table of the [wind] keys (WindParams). Each row names the key, the member
// it sets, its unit, allowed range, command-line flag and meaning; the file reader
// (parse_wind_table), the check of values set from code (validate), `treesway wind`'s flags
// and the docs' tables (docs/wind-format.md, compared by tests/params_docs_test.cpp) all go
// through it, so they cannot drift apart. Defaults are WindParams' member initialisers.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "treesway/core/error.h"
#include "treesway/wind/wind_params.h"

namespace treesway {

/// The docs' three key tables: keys of both modes, of the paper's mode, of the field's mode.
enum class WindSection { both, paper, field };

struct WindParamInfo {
  const char* key;  ///< [wind] key in a scene or wind file
  /// The member a number sets; monostate for the keys that are not plain numbers (mode,
  /// beaufort, spectrum, seed, paper_noise, profile), which the reader handles itself and the
  /// table lists for the docs.
  std::variant<std::monostate, double WindParams::*, int WindParams::*> member;
  const char* unit;  ///< as the docs and messages write it; "" when dimensionless
  double lo, hi;     ///< allowed [lo, hi]
  bool open_lo;      ///< lo itself not allowed: (lo, hi]
  /// 0 means "off" and is the default (loop_period): 0 is never checked against the range,
  /// and giving 0 or less is an error.
  bool zero_is_off;
  WindSection section;
  const char* flag;       ///< `treesway wind`'s flag, "" when it has none from the table
  const char* flag_help;  ///< its --help line
  const char* help;       ///< the docs' "meaning" column (Markdown)
  const char* default_text = nullptr;  ///< the docs' default when not the member's value
  const char* allowed_text = nullptr;  ///< the docs' allowed column when not the range
};

/// Every key, in the docs' order (both modes, paper mode, field mode).
const std::vector<WindParamInfo>& wind_param_table();

/// The rows that are plain numbers (member set).
inline bool is_number(const WindParamInfo& r) { return !std::holds_alternative<std::monostate>(r.member); }

/// Checks one value against its row; `where` names the key (file:line: wind.key, or the
/// key alone for code). InputError with the allowed range when it is outside.
void check_wind_value(const WindParamInfo& r, double v, const SourceLocation& where);

/// The docs' table of one section (Markdown).
std::string wind_params_markdown(WindSection section);

}  // namespace treesway
