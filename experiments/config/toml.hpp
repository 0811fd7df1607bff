// Configuration files (TOML): a strict reader.
//
// Every error names the file, the line and column, the field and the value, and the reason:
//   paper.toml:12:7: field 'masses.m_p' = -1: must be positive
//   paper.toml: missing required field 'controller.kp'
//   paper.toml:3:1: unknown key 'machine.foo'
// Unknown keys are errors everywhere (a misspelt key never falls back silently to a default).
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"

namespace pkmlab {

// A configuration file that cannot be used. line() and column() are 0 when the error has no
// position (a missing field, an unreadable file, a default value refused by validation).
class ConfigError : public Error {
 public:
  ConfigError(std::string file, std::uint32_t line, std::uint32_t column, std::string field,
              std::string value, std::string reason);

  // "FILE: missing required field 'FIELD'"
  static ConfigError missing(std::string file, std::string field);
  // "FILE:LINE:COL: unknown key 'FIELD'"
  static ConfigError unknown_key(std::string file, std::uint32_t line, std::uint32_t column,
                                 std::string field);
  // "FILE[:LINE:COL]: REASON" (syntax errors, unreadable files): no field.
  static ConfigError general(std::string file, std::uint32_t line, std::uint32_t column,
                             std::string reason);

  const std::string& file() const { return file_; }
  std::uint32_t line() const { return line_; }
  std::uint32_t column() const { return column_; }
  const std::string& field() const { return field_; }  // "section.key"; empty if none
  const std::string& value() const { return value_; }  // the value as written; may be empty
  const std::string& reason() const { return reason_; }

 private:
  ConfigError(std::string message, std::string file, std::uint32_t line, std::uint32_t column,
              std::string field, std::string value, std::string reason);
  std::string file_;
  std::uint32_t line_ = 0, column_ = 0;
  std::string field_, value_, reason_;
};

// A view of one table of a parsed TOML document that records which keys were read.
// Copies (and the subtables from sub()) share the document, which they keep alive.
//
//   TomlTable root = TomlTable::load("study.toml");
//   TomlTable sim = root.sub("simulation");          // optional: absent = empty
//   double dt = sim.positive("dt", 1e-3);             // optional key with a default
//   std::int64_t n = sim.integer_in("runs", 1, 100000);  // required
//   root.finish();                                    // throws on any key nobody read
//
// Getters throw ConfigError for a wrong type (naming the expected type), a non-finite number, a
// value out of range, and a missing key without a default. TOML integers are accepted where a
// number is wanted; TOML floats are not accepted where an integer is wanted.
class TomlTable {
 public:
  // Parses a document; `file` names it in messages (and is where its `extends` are resolved
  // from, as for load()). Syntax errors become ConfigError (line:col).
  static TomlTable parse(std::string_view text, const std::string& file);
  // Reads and parses a file, and the files it extends (toml_compose.cpp):
  //   extends = "base.toml"   or   extends = ["a.toml", "b.toml"]
  // at the top level, paths relative to the extending file's folder (failing that, to pkmlab's
  // own configurations, so that a shipped file copied elsewhere keeps its parts). The bases are
  // merged in order, each later one over the earlier, and the file's own keys over them all:
  // tables key by key, any other value (an array too) replaced whole. Every file of the chain
  // gets the reader's checks (a regular file, its size, its syntax); a cycle or a chain deeper
  // than kMaxExtendsDepth is refused. Messages name the file a key came from; a whole section a
  // base supplies that the command does not read is not an unknown key (the base may serve several
  // commands), a key of an entered section is. An unreadable file is a ConfigError naming the
  // file and the OS reason. `schema`, at the top level of any file, is the configuration format's
  // version (kConfigSchema, the default); another is refused.
  static TomlTable load(const std::string& path);
  static constexpr int kMaxExtendsDepth = 8;
  static constexpr std::int64_t kConfigSchema = 1;

  const std::string& file() const;
  const std::string& path() const { return path_; }  // dotted path of this table; "" for the root
  // The whole document as read; for a composed one (extends), the merged document written as
  // TOML (what the run used: run.json records it, --resume compares it).
  std::string_view source_text() const;
  // The files of the document: the bases of a composed one first (in merge order, each after
  // its own bases), the file itself last; each with its text as read.
  struct File {
    std::string path, text;
  };
  const std::vector<File>& files() const;
  bool present() const { return table_ != nullptr; }  // false for sub() of an absent section
  bool contains(std::string_view key) const;          // does not count as reading the key
  std::string field(std::string_view key) const;      // "path.key"

  double number(std::string_view key, std::optional<double> def = std::nullopt) const;
  // lo <= value <= hi
  double number_in(std::string_view key, double lo, double hi,
                   std::optional<double> def = std::nullopt) const;
  double positive(std::string_view key, std::optional<double> def = std::nullopt) const;
  double non_negative(std::string_view key, std::optional<double> def = std::nullopt) const;
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> def = std::nullopt) const;
  std::int64_t integer_in(std::string_view key, std::int64_t lo, std::int64_t hi,
                          std::optional<std::int64_t> def = std::nullopt) const;
  std::string string(std::string_view key,
                     std::optional<std::string_view> def = std::nullopt) const;
  // One of `allowed` (case-sensitive); the message lists them.
  std::string choice(std::string_view key, std::initializer_list<std::string_view> allowed,
                     std::optional<std::string_view> def = std::nullopt) const;
  std::string choice(std::string_view key, const std::vector<std::string_view>& allowed,
                     std::optional<std::string_view> def = std::nullopt) const;
  bool boolean(std::string_view key, std::optional<bool> def = std::nullopt) const;
  // Arrays of numbers or strings (every element of the type asked for); an empty array is refused.
  std::vector<double> number_list(std::string_view key,
                                  std::optional<std::vector<double>> def = std::nullopt) const;
  std::vector<std::string> string_list(
      std::string_view key, std::optional<std::vector<std::string>> def = std::nullopt) const;
  // The same for a list whose entries name distinct things (rows, factors, plants, parameters):
  // an entry given twice is refused at its second place, "FILE:LINE:COL: field 'k[i]' = v: given
  // twice (also as k[j])".
  std::vector<double> number_set(std::string_view key,
                                 std::optional<std::vector<double>> def = std::nullopt) const;
  std::vector<std::string> string_set(
      std::string_view key, std::optional<std::vector<std::string>> def = std::nullopt) const;

  // An optional subtable: absent gives an empty table (present() == false) on which every getter
  // returns its default. A key holding something other than a table is an error.
  TomlTable sub(std::string_view key) const;

  // The raw node (marked as read), or nullptr if absent: for values of several possible types.
  const toml::node* node(std::string_view key) const;
  bool is_string(std::string_view key) const;  // does not count as reading the key

  // Whether the document holds a value at the dotted path (does not count as reading it).
  bool has_path(const std::string& dotted_path) const;
  // A ConfigError at the key's value: "FILE:LINE:COL: field 'path.key' = VALUE: reason".
  ConfigError error(std::string_view key, const std::string& reason) const;
  // The same at element i of the array at `key`: "field 'path.key[i]' = ELEMENT: reason".
  ConfigError element_error(std::string_view key, std::size_t i, const std::string& reason) const;
  // The same for any dotted path of the document (e.g. a field named by a ParameterError);
  // `value` is used when the path is absent from the file (a default value).
  ConfigError error_at_path(const std::string& dotted_path, const std::string& value,
                            const std::string& reason) const;

  // Throws on the first key (in file order) of this table and of the subtables obtained through
  // sub(), recursively, that was never read: "unknown key 'machine.foo'".
  void finish() const;

  // The value as it would be written in TOML, for messages: 1.5, "foo", true, a table.
  static std::string describe(const toml::node& n);

 private:
  struct Document;  // toml_detail.hpp
  TomlTable(std::shared_ptr<Document> doc, const toml::table* table, std::string path);
  // Merges the files a parsed document extends (toml_compose.cpp), then from_document().
  static TomlTable compose(std::shared_ptr<Document> doc);
  // The root view of a parsed document, its schema checked.
  static TomlTable from_document(std::shared_ptr<Document> doc);
  // The file a node of the document came from (a composed document's nodes keep theirs).
  const std::string& file_of(const toml::node& n) const;
  const toml::node* find(std::string_view key) const;  // marks as read
  // The non-empty array at `key` (marked as read), nullptr when absent; another type is refused
  // as not `expected`.
  const toml::array* array_at(std::string_view key, const char* expected) const;
  double as_number(std::string_view key, const toml::node& n) const;
  std::int64_t as_integer(std::string_view key, const toml::node& n) const;
  [[noreturn]] void throw_missing(std::string_view key) const;
  [[noreturn]] void throw_type(std::string_view key, const toml::node& n,
                               const char* expected) const;

  std::shared_ptr<Document> doc_;
  const toml::table* table_ = nullptr;
  std::string path_;
};

// A name that becomes part of a file name (a row of Table 2, a study, a problem): 1 to 100 of
// letters, digits, '_', '-' and '.', not starting with '.'.
bool is_file_name(std::string_view name);
inline constexpr const char* kFileNameRule =
    "names a file: use letters, digits, '_', '-' and '.' (not leading), at most 100 characters";
// Throws Error "WHAT 'NAME': names a file: ..." unless is_file_name(name).
void check_file_name(const std::string& what, const std::string& name);

// The shortest text of a number as a TOML file would hold it (17 significant digits at most).
std::string shortest_number(double v);
// The TOML type of a node in words ("a string", "an integer", ...), for messages.
std::string toml_type_name(const toml::node& n);

// The provenance of a run from its configuration: the command line, the file as given, the
// document as read (source_text()) and, for a composed one, every file of its chain.
RunInfo run_info(const std::string& command, const std::string& config_file, const TomlTable& root,
                 std::optional<std::uint64_t> seed = std::nullopt);

}  // namespace pkmlab
