// Internal: a parameter struct's keys as one table of rows (key, member, unit, allowed range),
// read from a TOML table and checked from code by the same rows, so the two cannot drift
// apart (the tree file's sections: src/ifs/ifs_param_table.cpp, src/tree/tree_param_table.cpp;
// [sim] and [wind] have tables of their own with docs columns).
#pragma once

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "core/config.h"
#include "treesway/core/error.h"
#include "treesway/core/math.h"

namespace treesway::config {

/// One key of struct S. A Vec2 is a per-level pair [trunk, deepest] or one number for both;
/// a Vec3 a colour. `whole`: the numbers must be whole.
template <class S>
struct ParamRow {
  const char* key;
  std::variant<float S::*, double S::*, int S::*, bool S::*, Vec2 S::*, Vec3 S::*> member;
  double lo, hi;
  const char* unit = "";
  bool whole = false;
};

/// Reads every row's key of `t` into `s` (absent keys keep their value; each is marked as
/// known). Errors name file:line and key.
template <class S>
void read_rows(Table& t, S& s, const std::vector<ParamRow<S>>& rows) {
  for (const ParamRow<S>& r : rows) {
    if (auto m = std::get_if<float S::*>(&r.member)) s.**m = float(t.number(r.key, s.**m, r.lo, r.hi, r.unit));
    else if (auto d = std::get_if<double S::*>(&r.member)) s.**d = t.number(r.key, s.**d, r.lo, r.hi, r.unit);
    else if (auto i = std::get_if<int S::*>(&r.member)) s.**i = t.integer(r.key, s.**i, int(r.lo), int(r.hi));
    else if (auto b = std::get_if<bool S::*>(&r.member)) s.**b = t.boolean(r.key, s.**b);
    else if (auto v2 = std::get_if<Vec2 S::*>(&r.member)) {
      const Vec2 v = t.range(r.key, s.**v2, r.lo, r.hi, r.unit);
      if (r.whole)
        for (int k = 0; k < 2; ++k)
          if (v[k] != std::floor(v[k]))
            throw InputError(t.where(r.key), "must be a whole number or two whole numbers");
      s.**v2 = v;
    } else if (auto v3 = std::get_if<Vec3 S::*>(&r.member)) {
      s.**v3 = t.vec3(r.key, s.**v3, r.lo, r.hi, r.unit);
    }
  }
}

/// Checks the values of `s` set from code against the same rows: InputError naming
/// `prefix + key` (e.g. "leaves.size") at `where`.
template <class S>
void check_rows(const S& s, const std::vector<ParamRow<S>>& rows, const std::string& prefix,
                const SourceLocation& where = {}) {
  for (const ParamRow<S>& r : rows) {
    const std::string name = prefix + r.key;
    auto one = [&](double v) {
      require_range(v, r.lo, r.hi, name, where, r.unit);
      if (r.whole && v != std::floor(v)) throw InputError(where, name + ": must be a whole number");
    };
    if (auto m = std::get_if<float S::*>(&r.member)) one(s.**m);
    else if (auto d = std::get_if<double S::*>(&r.member)) one(s.**d);
    else if (auto i = std::get_if<int S::*>(&r.member)) one(s.**i);
    else if (auto v2 = std::get_if<Vec2 S::*>(&r.member)) one((s.**v2)[0]), one((s.**v2)[1]);
    else if (auto v3 = std::get_if<Vec3 S::*>(&r.member)) one((s.**v3)[0]), one((s.**v3)[1]), one((s.**v3)[2]);
  }
}

}  // namespace treesway::config
