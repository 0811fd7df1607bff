// How a machine builds its parameter specs (core/parameters.hpp): each kind of parameter gets
// the range the models are meant for (a table-top to shop-floor machine), the same on every
// machine, and a spec that a Monte-Carlo study may draw is marked so.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "core/parameters.hpp"

namespace pkmlab {

// Appends a spec of `kind` with that kind's range to `specs` and returns it (valid until the
// next append).
inline ParameterSpec* add_parameter_spec(ParameterSpecs& specs, std::string name, std::string unit,
                                         ParameterKind kind, double default_value,
                                         std::string description) {
  using K = ParameterKind;
  ParameterSpec p;
  p.name = std::move(name);
  p.unit = std::move(unit);
  p.kind = kind;
  p.default_value = default_value;
  p.description = std::move(description);
  switch (kind) {
    case K::Geometry:
      p.lower = 0.0, p.upper = 10.0, p.lower_open = true;
      p.range_reason = "a machine of at most 10 m";
      break;
    case K::Mass:
      p.lower = 0.0, p.upper = 1e3, p.lower_open = true;
      p.range_reason = "bodies of at most 1 t: the models are not meant for more";
      break;
    case K::Inertia:
      p.lower = 0.0, p.upper = 1e3;
      p.range_reason = "at most 1000 kg m^2";
      break;
    case K::Fraction:
    case K::Model:
      p.lower = 0.0, p.upper = 1.0;
      break;
    case K::Gravity:
      p.lower = 0.0, p.upper = 100.0;
      p.range_reason = "at most 10 times the Earth's";
      break;
    case K::Choice:
      break;
  }
  specs.push_back(std::move(p));
  return &specs.back();
}

// Marks `p` as drawn by Monte-Carlo studies ([vary.<vary_key>], trial stream `stream`, its
// trials.csv column and its label in reports).
inline void set_drawn(ParameterSpec* p, DrawMode mode, std::string vary_key, std::uint64_t stream,
                      std::string column, std::string label) {
  p->draw = mode;
  p->vary_key = std::move(vary_key);
  p->stream = stream;
  p->column = std::move(column);
  p->label = std::move(label);
}

}  // namespace pkmlab
