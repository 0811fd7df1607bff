#include "experiments/config/toml.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <tuple>
#include <unordered_set>
#include <utility>
#include <vector>

#include "core/types.hpp"
#include "experiments/config/toml_detail.hpp"
#include "experiments/config/toml_syntax.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace toml_detail {

// Strings of a configuration end up in file names, CSV cells, markdown tables and terminal
// lines: none may hold a control character (a newline would split a CSV row or a table row).
const char* const kNoControlCharacters =
    "must not contain control characters (U+0000 to U+001F, U+007F: a newline, a tab, a NUL)";
bool is_control_character(char c) {
  const auto u = static_cast<unsigned char>(c);
  return u < 0x20 || u == 0x7f;
}
bool has_control_character(const std::string& s) {
  return std::any_of(s.begin(), s.end(), is_control_character);
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

}  // namespace toml_detail

using toml_detail::has_control_character;
using toml_detail::kNoControlCharacters;
using toml_detail::type_name;

namespace {

std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return format_double(v);  // the shortest round trip, as in the CSV files
}

std::string position_prefix(const std::string& file, std::uint32_t line, std::uint32_t column) {
  std::string s = file;
  if (line > 0) {
    s += ':' + std::to_string(line);
    if (column > 0) s += ':' + std::to_string(column);
  }
  return s;
}

std::string toml_quoted(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (toml_detail::is_control_character(ch)) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
      out += buf;
    } else {
      out += ch;
    }
  }
  out += '"';
  return out;
}

std::pair<std::uint32_t, std::uint32_t> position_of(const toml::source_region& r) {
  return {static_cast<std::uint32_t>(r.begin.line), static_cast<std::uint32_t>(r.begin.column)};
}

// A syntax error, at the field of its line when the line holds a `key = value`.
ConfigError syntax_error(const std::string& file, std::string_view text,
                         const toml::source_region& where, std::string_view description) {
  const auto [line, col] = position_of(where);
  const std::string reason = "TOML syntax error: " + std::string(description);
  const std::string field = toml_key_at(text, line, col);
  if (field.empty()) return ConfigError::general(file, line, col, reason);
  return ConfigError(file, line, col, field, {}, reason);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ConfigError

ConfigError::ConfigError(std::string message, std::string file, std::uint32_t line,
                         std::uint32_t column, std::string field, std::string value,
                         std::string reason)
    : Error(std::move(message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)),
      value_(std::move(value)),
      reason_(std::move(reason)) {}

ConfigError::ConfigError(std::string file, std::uint32_t line, std::uint32_t column,
                         std::string field, std::string value, std::string reason)
    : ConfigError(position_prefix(file, line, column) + ": field '" + field + "'" +
                      (value.empty() ? std::string() : " = " + value) + ": " + reason,
                  file, line, column, field, value, reason) {}

ConfigError ConfigError::missing(std::string file, std::string field) {
  std::string msg = file + ": missing required field '" + field + "'";
  return ConfigError(std::move(msg), std::move(file), 0, 0, std::move(field), {},
                     "missing required field");
}

ConfigError ConfigError::unknown_key(std::string file, std::uint32_t line, std::uint32_t column,
                                     std::string field) {
  std::string msg = position_prefix(file, line, column) + ": unknown key '" + field + "'";
  return ConfigError(std::move(msg), std::move(file), line, column, std::move(field), {},
                     "unknown key");
}

ConfigError ConfigError::general(std::string file, std::uint32_t line, std::uint32_t column,
                                 std::string reason) {
  std::string msg = position_prefix(file, line, column) + ": " + reason;
  return ConfigError(std::move(msg), std::move(file), line, column, {}, {}, std::move(reason));
}

// ---------------------------------------------------------------------------------------------
// TomlTable

TomlTable::TomlTable(std::shared_ptr<Document> doc, const toml::table* table, std::string path)
    : doc_(std::move(doc)), table_(table), path_(std::move(path)) {}

namespace toml_detail {

toml::table parse_table(std::string_view text, const std::string& file) {
#if TOML_EXCEPTIONS
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw syntax_error(file, text, e.source(), e.description());
  }
#else
  toml::parse_result res = toml::parse(text, file);
  if (!res) throw syntax_error(file, text, res.error().source(), res.error().description());
  return std::move(res).table();
#endif
}

}  // namespace toml_detail

TomlTable TomlTable::parse(std::string_view text, const std::string& file) {
  auto doc = std::make_shared<Document>();
  doc->file = file;
  doc->text = std::string(text);
  doc->root = toml_detail::parse_table(doc->text, file);
  doc->files = {{file, doc->text}};
  return compose(std::move(doc));
}

const std::string& TomlTable::file() const { return doc_->file; }
std::string_view TomlTable::source_text() const { return doc_->text; }

std::string TomlTable::field(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool TomlTable::contains(std::string_view key) const {
  return table_ != nullptr && table_->get(key) != nullptr;
}

bool TomlTable::is_string(std::string_view key) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  return n != nullptr && n->is_string();
}

const toml::node* TomlTable::find(std::string_view key) const {
  if (!table_) return nullptr;
  const toml::node* n = table_->get(key);
  if (n) doc_->read.insert(n);
  return n;
}

const toml::node* TomlTable::node(std::string_view key) const { return find(key); }

const toml::array* TomlTable::array_at(std::string_view key, const char* expected) const {
  const toml::node* n = find(key);
  if (!n) return nullptr;
  const auto* arr = n->as_array();
  if (!arr) throw_type(key, *n, expected);
  if (arr->empty()) throw error(key, "must not be empty");
  return arr;
}

std::string TomlTable::describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return toml_quoted(n.as_string()->get());
    case toml::node_type::integer:
      return std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return shortest(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return n.as_boolean()->get() ? "true" : "false";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date: {
      std::ostringstream os;
      os << n.as_date()->get();
      return os.str();
    }
    case toml::node_type::time: {
      std::ostringstream os;
      os << n.as_time()->get();
      return os.str();
    }
    case toml::node_type::date_time: {
      std::ostringstream os;
      os << n.as_date_time()->get();
      return os.str();
    }
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

ConfigError TomlTable::error(std::string_view key, const std::string& reason) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  if (!n) return ConfigError(file(), 0, 0, field(key), {}, reason);
  const auto [line, col] = position_of(n->source());
  return ConfigError(file_of(*n), line, col, field(key), describe(*n), reason);
}

ConfigError TomlTable::element_error(std::string_view key, std::size_t i,
                                     const std::string& reason) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  const toml::array* arr = n ? n->as_array() : nullptr;
  const std::string name = field(key) + "[" + std::to_string(i) + "]";
  if (!arr || i >= arr->size()) return ConfigError(file(), 0, 0, name, {}, reason);
  const toml::node& e = *arr->get(i);
  const auto [line, col] = position_of(e.source());
  return ConfigError(file_of(e), line, col, name, describe(e), reason);
}

bool TomlTable::has_path(const std::string& dotted_path) const {
  return toml::at_path(doc_->root, dotted_path).node() != nullptr;
}

ConfigError TomlTable::error_at_path(const std::string& dotted_path, const std::string& value,
                                     const std::string& reason) const {
  const toml::node* n = toml::at_path(doc_->root, dotted_path).node();
  if (!n) return ConfigError(file(), 0, 0, dotted_path, value, reason);
  const auto [line, col] = position_of(n->source());
  return ConfigError(file_of(*n), line, col, dotted_path, describe(*n), reason);
}

void TomlTable::throw_missing(std::string_view key) const {
  throw ConfigError::missing(file(), field(key));
}

void TomlTable::throw_type(std::string_view key, const toml::node& n, const char* expected) const {
  throw error(key, std::string("expected ") + expected + ", got " + type_name(n));
}

double TomlTable::as_number(std::string_view key, const toml::node& n) const {
  double v = 0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    throw_type(key, n, "a number");
  }
  if (!std::isfinite(v)) throw error(key, "must be a finite number");
  return v;
}

std::int64_t TomlTable::as_integer(std::string_view key, const toml::node& n) const {
  const auto* i = n.as_integer();
  if (!i) throw_type(key, n, "an integer");
  return i->get();
}

double TomlTable::number(std::string_view key, std::optional<double> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  return as_number(key, *n);
}

double TomlTable::number_in(std::string_view key, double lo, double hi,
                            std::optional<double> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  const double v = as_number(key, *n);
  if (!(v >= lo && v <= hi))
    throw error(key, "must lie in [" + shortest(lo) + ", " + shortest(hi) + "]");
  return v;
}

double TomlTable::positive(std::string_view key, std::optional<double> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  const double v = as_number(key, *n);
  if (!(v > 0.0)) throw error(key, "must be positive");
  return v;
}

double TomlTable::non_negative(std::string_view key, std::optional<double> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  const double v = as_number(key, *n);
  if (!(v >= 0.0)) throw error(key, "must be non-negative");
  return v;
}

std::int64_t TomlTable::integer(std::string_view key, std::optional<std::int64_t> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  return as_integer(key, *n);
}

std::int64_t TomlTable::integer_in(std::string_view key, std::int64_t lo, std::int64_t hi,
                                   std::optional<std::int64_t> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  const std::int64_t v = as_integer(key, *n);
  if (v < lo || v > hi)
    throw error(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string TomlTable::string(std::string_view key, std::optional<std::string_view> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return std::string(*def);
  }
  const auto* s = n->as_string();
  if (!s) throw_type(key, *n, "a string");
  if (has_control_character(s->get())) throw error(key, kNoControlCharacters);
  return s->get();
}

std::string TomlTable::choice(std::string_view key, std::initializer_list<std::string_view> allowed,
                              std::optional<std::string_view> def) const {
  return choice(key, std::vector<std::string_view>(allowed), def);
}

std::string TomlTable::choice(std::string_view key, const std::vector<std::string_view>& allowed,
                              std::optional<std::string_view> def) const {
  std::string s = string(key, def);
  if (std::find(allowed.begin(), allowed.end(), std::string_view(s)) != allowed.end()) return s;
  std::string list;
  for (const std::string_view a : allowed) {
    if (!list.empty()) list += ", ";
    list += toml_quoted(a);
  }
  throw error(key, "must be one of " + list);
}

bool TomlTable::boolean(std::string_view key, std::optional<bool> def) const {
  const toml::node* n = find(key);
  if (!n) {
    if (!def) throw_missing(key);
    return *def;
  }
  const auto* b = n->as_boolean();
  if (!b) throw_type(key, *n, "a boolean (true or false)");
  return b->get();
}

TomlTable TomlTable::sub(std::string_view key) const {
  const toml::node* n = find(key);
  if (!n) return TomlTable(doc_, nullptr, field(key));
  const toml::table* t = n->as_table();
  if (!t) throw_type(key, *n, "a table");
  doc_->subs.insert(n);
  return TomlTable(doc_, t, field(key));
}

void TomlTable::finish() const {
  if (!table_) return;
  struct Unknown {
    std::uint32_t line, column;
    std::string field, file;
  };
  std::vector<Unknown> unknown;
  auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [k, v] : t) {
      const std::string f =
          prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (doc_->read.count(&v) == 0) {
        // A whole subsection, from a file this one extends, of a section the command reads
        // ([controllers.ridc2] where it reads [controllers.idc]) serves other commands: not
        // unknown here. A top-level section nobody reads is unknown wherever it comes from.
        if (v.is_table() && !prefix.empty() && file_of(v) != doc_->file) continue;
        auto pos = position_of(k.source());
        if (pos.first == 0) pos = position_of(v.source());
        unknown.push_back({pos.first, pos.second, f, file_of(v)});
      } else if (doc_->subs.count(&v) != 0) {
        self(self, *v.as_table(), f);
      }
    }
  };
  walk(walk, *table_, path_);
  if (unknown.empty()) return;
  const auto first =
      std::min_element(unknown.begin(), unknown.end(), [&](const auto& x, const auto& y) {
        // The file's own keys first, then each file's in its order.
        const bool xo = x.file != doc_->file, yo = y.file != doc_->file;
        return std::tie(xo, x.file, x.line, x.column) < std::tie(yo, y.file, y.line, y.column);
      });
  throw ConfigError::unknown_key(first->file, first->line, first->column, first->field);
}

std::string shortest_number(double v) { return shortest(v); }

bool is_file_name(std::string_view name) {
  if (name.empty() || name.size() > 100 || name.front() == '.') return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
          c == '-' || c == '.'))
      return false;
  return true;
}

void check_file_name(const std::string& what, const std::string& name) {
  if (!is_file_name(name)) throw Error(what + " '" + name + "': " + kFileNameRule);
}
std::string toml_type_name(const toml::node& n) { return type_name(n); }

}  // namespace pkmlab
