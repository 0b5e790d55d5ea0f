// Internal: validated reading of TOML description files (trees, wind, scenes).
// Every read names its key, checks type and range, and reports file:line on error; finish()
// rejects keys nobody read (typos), so "lenght = 3" is an error, not a silent default.
// Not a public header: toml++ stays a private dependency of the library.
#pragma once

#include <toml++/toml.h>

#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "treesway/core/error.h"
#include "treesway/core/math.h"

namespace treesway::config {

/// Parses TOML text; syntax errors become InputError "file:line:col: message".
toml::table parse(const std::string& text, const std::string& file);
/// Reads a whole input file as text. Refuses (InputError naming the file) anything that is not
/// a regular file (directories, devices such as /dev/zero, pipes) and files larger than
/// `max_bytes` (the message names the --max-file-size flag); `what` names the kind of file
/// in messages ("tree file", "scene file").
/// `v` as %g writes it, without the exponent's sign and padding (1e6, 1e-6): how the docs'
/// generated tables and range messages write numbers.
std::string short_number(double v);

std::string read_input_file(const std::string& path, size_t max_bytes, const std::string& what);
/// Reads and parses a file (read_input_file); a missing or unreadable file is an InputError naming it.
toml::table parse_file(const std::string& path, size_t max_bytes, const std::string& what = "file");

class Table {
 public:
  /// `prefix` is the dotted path of this table ("" for the root, "trunk", "maps[2]").
  Table(const toml::table& table, std::string file, std::string prefix);

  bool has(const std::string& key) const;
  double number(const std::string& key, double fallback, double lo, double hi, const std::string& unit = {});
  int integer(const std::string& key, int fallback, int lo, int hi);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::string& fallback, std::initializer_list<const char*> allowed);
  /// An array of exactly 3 numbers, each in [lo, hi].
  Vec3 vec3(const std::string& key, Vec3 fallback, double lo, double hi, const std::string& unit = {});
  /// A 2-element array [a, b] of numbers in [lo, hi], or a single number (meaning [x, x]).
  Vec2 range(const std::string& key, Vec2 fallback, double lo, double hi, const std::string& unit = {});
  /// A sub-table; nullopt when absent. Error when present with another type.
  std::optional<Table> table(const std::string& key);
  /// An array of tables ([[key]]); empty when absent.
  std::vector<Table> tables(const std::string& key);

  /// Where `key` is (its line when present, else the table's line).
  SourceLocation where(const std::string& key) const;
  /// Throws InputError for the first key that no accessor read, naming file:line and the
  /// keys that are allowed here.
  void finish() const;
  const std::string& file() const { return file_; }

 private:
  const toml::node* get(const std::string& key);
  [[noreturn]] void type_error(const std::string& key, const std::string& expected) const;
  std::string dotted(const std::string& key) const;

  const toml::table* table_;
  std::string file_, prefix_;
  std::set<std::string> used_;
};

}  // namespace treesway::config
