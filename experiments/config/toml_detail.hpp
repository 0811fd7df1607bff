// What toml.cpp and toml_lists.cpp share (internal to experiments/config).
#pragma once

#include <toml++/toml.h>

#include <string>

namespace pkmlab::toml_detail {

// Strings of a configuration end up in file names, CSV cells, markdown tables and terminal
// lines: none may hold a control character (a newline would split a CSV row or a table row).
extern const char* const kNoControlCharacters;
bool is_control_character(char c);
bool has_control_character(const std::string& s);
// "a string", "an integer", ... for messages.
std::string type_name(const toml::node& n);

}  // namespace pkmlab::toml_detail
