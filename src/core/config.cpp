#include "core/config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace treesway::config {

toml::table parse(const std::string& text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
}

std::string read_input_file(const std::string& path, size_t max_bytes, const std::string& what) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);  // follows symbolic links
  if (ec || !std::filesystem::exists(st))
    throw InputError("cannot read " + what + " '" + path + "': no such file or not readable");
  if (std::filesystem::is_directory(st)) throw InputError("'" + path + "' is a directory, not a " + what);
  if (!std::filesystem::is_regular_file(st))
    throw InputError("'" + path + "' is not a regular file (a device, pipe or socket); " + what +
                     "s are read from regular files only");
  const auto size = std::filesystem::file_size(path, ec);
  const auto too_big = [&](const std::string& size_text) {
    return InputError("'" + path + "' is " + size_text + "; a " + what + " may have at most " +
                      std::to_string(max_bytes) + " bytes (raise the limit with --max-file-size)");
  };
  if (!ec && size > max_bytes) throw too_big(std::to_string(size) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + what + " '" + path + "': not readable");
  // Read at most max_bytes + 1 whatever the size said: a file that grows while it is read
  // (or a /proc file that reports size 0) still cannot make us read without end.
  std::string text;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) throw too_big("more than " + std::to_string(max_bytes) + " bytes");
  }
  if (in.bad()) throw InputError("cannot read " + what + " '" + path + "': read error");
  return text;
}

toml::table parse_file(const std::string& path, size_t max_bytes, const std::string& what) {
  return parse(read_input_file(path, max_bytes, what), path);
}

Table::Table(const toml::table& table, std::string file, std::string prefix)
    : table_(&table), file_(std::move(file)), prefix_(std::move(prefix)) {}

std::string Table::dotted(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

SourceLocation Table::where(const std::string& key) const {
  const toml::node* n = table_->get(key);
  const auto& src = n ? n->source() : table_->source();
  return SourceLocation{file_, static_cast<int>(src.begin.line), dotted(key)};
}

bool Table::has(const std::string& key) const { return table_->contains(key); }

const toml::node* Table::get(const std::string& key) {
  used_.insert(key);
  return table_->get(key);
}

void Table::type_error(const std::string& key, const std::string& expected) const {
  throw InputError(where(key), "wrong type: expected " + expected);
}

double Table::number(const std::string& key, double fallback, double lo, double hi, const std::string& unit) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  double v;
  if (auto f = n->value_exact<double>()) v = *f;
  else if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
  else type_error(key, "a number");
  if (!std::isfinite(v)) throw InputError(where(key), "must be a finite number");
  require_range(v, lo, hi, "value", where(key), unit);
  return v;
}

int Table::integer(const std::string& key, int fallback, int lo, int hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto i = n->value_exact<int64_t>();
  if (!i) type_error(key, "an integer");
  require_range(static_cast<double>(*i), lo, hi, "value", where(key));
  return static_cast<int>(*i);
}

bool Table::boolean(const std::string& key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto b = n->value_exact<bool>();
  if (!b) type_error(key, "true or false");
  return *b;
}

std::string Table::string(const std::string& key, const std::string& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto s = n->value_exact<std::string>();
  if (!s) type_error(key, "a string");
  return *s;
}

std::string Table::choice(const std::string& key, const std::string& fallback,
                          std::initializer_list<const char*> allowed) {
  std::string v = string(key, fallback);
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return v;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  throw InputError(where(key), "'" + v + "' is not allowed (allowed: " + list + ")");
}

Vec3 Table::vec3(const std::string& key, Vec3 fallback, double lo, double hi, const std::string& unit) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) type_error(key, "an array of 3 numbers");
  Vec3 out;
  for (int k = 0; k < 3; ++k) {
    const toml::node& e = *a->get(static_cast<size_t>(k));
    double v;
    if (auto f = e.value_exact<double>()) v = *f;
    else if (auto i = e.value_exact<int64_t>()) v = static_cast<double>(*i);
    else type_error(key, "an array of 3 numbers");
    require_range(v, lo, hi, "component " + std::to_string(k), where(key), unit);
    out[k] = static_cast<float>(v);
  }
  return out;
}

Vec2 Table::range(const std::string& key, Vec2 fallback, double lo, double hi, const std::string& unit) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto num = [&](const toml::node& e) {
    double v;
    if (auto f = e.value_exact<double>()) v = *f;
    else if (auto i = e.value_exact<int64_t>()) v = static_cast<double>(*i);
    else type_error(key, "a number or an array [from, to] of 2 numbers");
    require_range(v, lo, hi, "value", where(key), unit);
    return static_cast<float>(v);
  };
  if (const toml::array* a = n->as_array()) {
    if (a->size() != 2) type_error(key, "a number or an array [from, to] of 2 numbers");
    return {num(*a->get(0)), num(*a->get(1))};
  }
  const float v = num(*n);
  return {v, v};
}

std::optional<Table> Table::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) type_error(key, "a table");
  return Table(*t, file_, dotted(key));
}

std::vector<Table> Table::tables(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<Table> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) type_error(key, "an array of tables ([[" + dotted(key) + "]])");
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    if (!t) type_error(key, "an array of tables");
    out.emplace_back(*t, file_, dotted(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

void Table::finish() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (used_.count(key)) continue;
    std::string allowed;
    for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
    throw InputError(where(key), "unknown key (allowed here: " + (allowed.empty() ? "none" : allowed) + ")");
  }
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  std::string s = buf;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exp = s.substr(e + 1);
  const bool negative = exp[0] == '-';
  exp = exp.substr(exp[0] == '-' || exp[0] == '+' ? 1 : 0);
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return s.substr(0, e + 1) + (negative ? "-" : "") + exp;
}

}  // namespace treesway::config
