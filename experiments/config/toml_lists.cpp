// TomlTable's array readers (experiments/config/toml.hpp): lists of numbers and strings, and the
// sets among them whose entries must be distinct.
#include <cmath>
#include <string>
#include <vector>

#include "experiments/config/toml.hpp"
#include "experiments/config/toml_detail.hpp"

namespace pkmlab {

using toml_detail::has_control_character;
using toml_detail::kNoControlCharacters;
using toml_detail::type_name;

std::vector<double> TomlTable::number_list(std::string_view key,
                                           std::optional<std::vector<double>> def) const {
  const toml::array* arr = array_at(key, "an array of numbers");
  if (!arr) {
    if (!def) throw_missing(key);
    return *def;
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    if (const auto* f = e.as_floating_point()) {
      out.push_back(f->get());
    } else if (const auto* k = e.as_integer()) {
      out.push_back(static_cast<double>(k->get()));
    } else {
      throw element_error(key, i, std::string("expected a number, got ") + type_name(e));
    }
    if (!std::isfinite(out.back())) throw element_error(key, i, "must be a finite number");
  }
  return out;
}

namespace {

template <class T>
void refuse_repeats(const TomlTable& t, std::string_view key, const std::vector<T>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (v[i] == v[j])
        throw t.element_error(key, i,
                              "given twice (also as " + std::string(key) + "[" + std::to_string(j) +
                                  "]); each entry must be distinct");
}

}  // namespace

std::vector<double> TomlTable::number_set(std::string_view key,
                                          std::optional<std::vector<double>> def) const {
  std::vector<double> v = number_list(key, std::move(def));
  refuse_repeats(*this, key, v);
  return v;
}

std::vector<std::string> TomlTable::string_set(std::string_view key,
                                               std::optional<std::vector<std::string>> def) const {
  std::vector<std::string> v = string_list(key, std::move(def));
  refuse_repeats(*this, key, v);
  return v;
}

std::vector<std::string> TomlTable::string_list(std::string_view key,
                                                std::optional<std::vector<std::string>> def) const {
  const toml::array* arr = array_at(key, "an array of strings");
  if (!arr) {
    if (!def) throw_missing(key);
    return *def;
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const auto* str = arr->get(i)->as_string();
    if (!str)
      throw element_error(key, i, std::string("expected a string, got ") + type_name(*arr->get(i)));
    if (has_control_character(str->get())) throw element_error(key, i, kNoControlCharacters);
    out.push_back(str->get());
  }
  return out;
}

}  // namespace pkmlab
