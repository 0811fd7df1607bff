#include "experiments/config/toml_syntax.hpp"

#include <algorithm>
#include <vector>

namespace pkmlab {

// The dotted key of the value at (line, column) (1-based) of a document: the keys of the
// `key = value` (and of the inline tables it sits in) before the column on that line, under the
// last [table] header before it ("" when there is none): to name the field of a syntax error in
// a value (e.g. an integer beyond 64 bits).
std::string toml_key_at(std::string_view text, std::uint32_t line, std::uint32_t column) {
  auto trim = [](std::string_view v) {
    while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
    while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\r'))
      v.remove_suffix(1);
    return v;
  };
  std::string table;
  std::uint32_t n = 0;
  for (std::size_t at = 0; at <= text.size() && ++n <= line;) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view l = text.substr(at, end - at);
    at = end + 1;
    if (n < line) {
      const std::string_view h = trim(l);
      const std::size_t close = h.find(']');
      if (!h.empty() && h.front() == '[' && close != std::string_view::npos)
        table = std::string(trim(h.substr(0, close).substr(h.rfind('[', close) + 1)));
      continue;
    }
    // The keys before the column, outside strings: `a = { b = 1, c = <here>` gives a.c.
    std::vector<std::string> keys;
    std::string last, open;  // open: the brackets '{' and '[' not yet closed
    std::size_t from = 0;
    char quote = 0;
    const std::size_t stop = std::min<std::size_t>(column > 0 ? column - 1 : 0, l.size());
    for (std::size_t i = 0; i < stop; ++i) {
      const char c = l[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#') {
        return {};
      } else if (c == '=') {
        last = std::string(trim(l.substr(from, i - from)));
      } else if (c == '[') {
        open += c;
      } else if (c == ']') {
        if (!open.empty() && open.back() == '[') open.pop_back();
      } else if (!open.empty() && open.back() == '[') {
        continue;  // inside an array: its elements belong to `last`
      } else if (c == '{') {
        if (!last.empty()) keys.push_back(last);
        open += c;
        last.clear();
        from = i + 1;
      } else if (c == ',') {
        last.clear();
        from = i + 1;
      } else if (c == '}') {
        if (!keys.empty()) keys.pop_back();
        if (!open.empty()) open.pop_back();
        from = i + 1;
      }
    }
    if (last.empty()) return {};
    std::string field = table;
    keys.push_back(last);
    for (const std::string& k : keys) field += (field.empty() ? "" : ".") + k;
    return field;
  }
  return {};
}

}  // namespace pkmlab
