// What toml.cpp, toml_lists.cpp and toml_compose.cpp share (internal to experiments/config).
#pragma once

#include <toml++/toml.h>

#include <string>
#include <unordered_set>
#include <vector>

#include "experiments/config/toml.hpp"

namespace pkmlab {

struct TomlTable::Document {
  std::string file;  // the file given to load() (or the name given to parse())
  std::string text;  // as read; a composed document's merged text (TomlTable::source_text)
  toml::table root;
  std::vector<File> files;                     // the chain, this file last
  std::unordered_set<const toml::node*> read;  // keys whose values were asked for
  std::unordered_set<const toml::node*> subs;  // tables entered through sub()
};

}  // namespace pkmlab

namespace pkmlab::toml_detail {

// Strings of a configuration end up in file names, CSV cells, markdown tables and terminal
// lines: none may hold a control character (a newline would split a CSV row or a table row).
extern const char* const kNoControlCharacters;
bool is_control_character(char c);
bool has_control_character(const std::string& s);
// Parses a TOML document; a syntax error is a ConfigError at its field (file:line:column).
toml::table parse_table(std::string_view text, const std::string& file);
// "a string", "an integer", ... for messages.
std::string type_name(const toml::node& n);

}  // namespace pkmlab::toml_detail
