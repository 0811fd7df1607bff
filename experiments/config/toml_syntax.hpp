// Naming the field of a TOML syntax error (experiments/config/toml.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace pkmlab {

// The dotted key of the value at (line, column) (1-based) of a TOML document: the keys of the
// `key = value` (and of the inline tables it sits in) before the column on that line, under the
// last [table] header before it; "" when there is none. E.g. "[o]\nlocal = { x = 1e999 }" at the
// number gives "o.local.x".
std::string toml_key_at(std::string_view text, std::uint32_t line, std::uint32_t column);

}  // namespace pkmlab
