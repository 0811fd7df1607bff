// What a controller is built from besides its own parameters, and the vocabulary of the
// parameter structs' visit() (docs/ARCHITECTURE.md, "Adding a controller").
//
// Every controller's parameter struct lists its fields once, for every reader and writer: key,
// range, unit, and the default in the struct's initialiser:
//   template <class V> void visit(V&& v) {
//     v.number("K", K, Bound::positive(1e7), "N s/m");        // a double in (0, 1e7]
//     v.number("a", a, Bound::non_negative(1.0).upper_open().because("why"), "");  // in [0, 1)
//     v.optional_number("X_M", X_M, Bound::non_negative(1e6), "kg");  // std::optional<double>
//     v.integer("bound_samples", bound_samples, 2, 1000000); // an int in [lo, hi]
//     v.choice("bounds", bounds, {"paper1", "paper2", "computed"});  // a std::string
//   }
// The configuration reader, the gain optimisation and the robust design set and read fields by
// these keys; nothing re-serialises a section. The result files name a controller's parameters
// by the same keys, in the same units (declared_values(): its effective parameters, e.g. RIDC's
// bounds as computed), then whatever it derives from them (IDC's K_P, K_D).
#pragma once

#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

// The range of a numeric parameter: lo < v (lo_open) or lo <= v, and v < hi (hi_open) or v <= hi;
// a value that is not finite is never in it. Every parameter has an upper limit too: a value
// beyond what the models are meant for is refused, not run. `reason`, where the ends alone do not
// say what the field is or why its range is that one (a damping ratio <= 0 is not asymptotically
// stable), is added to the messages; it is a declaration's string literal, not owned. Ends and
// reason chain: Bound::non_negative(1.0).upper_open().because("...") is [0, 1).
struct Bound {
  double lo = 0, hi = 0;
  bool lo_open = true;
  bool hi_open = false;
  std::string_view reason = {};
  static constexpr Bound positive(double hi) { return {0.0, hi, true}; }
  static constexpr Bound non_negative(double hi) { return {0.0, hi, false}; }
  constexpr Bound upper_open() const {
    Bound b = *this;
    b.hi_open = true;
    return b;
  }
  constexpr Bound because(std::string_view why) const {
    Bound b = *this;
    b.reason = why;
    return b;
  }
  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};
// "must be positive and at most 1e+07", "must lie in [1, 1000]", "must be >= 0 and less than 1
// (<reason>)" and the like, for messages.
std::string bound_text(const Bound& b);

// A declared number's check, for the configuration reader's key access and for a parameter
// struct built in code alike: ParameterError (field, value, the bound in words) unless v is within
// b; and an integer's, unless v is a whole number in [lo, hi].
inline void require_in_bound(const std::string& field, double v, Bound b) {
  if (!b.contains(v)) throw ParameterError(field, v, bound_text(b));
}
inline void require_integer_in(const std::string& field, double v, int lo, int hi) {
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    throw ParameterError(
        field, v, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// The numeric fields of a parameter struct in declaration order: every number and optional
// number, its value (none for an optional one left unset) and its unit. Integers are settings of
// how a controller is built (RIDC's bound_samples), not its parameters: they are not listed.
struct DeclaredField {
  std::string key;
  std::optional<double> value;
  std::string unit;  // "" dimensionless
  Bound bound;
};
template <class P>
std::vector<DeclaredField> declared_fields(P p) {
  struct Collector {
    std::vector<DeclaredField> out;
    void number(std::string_view k, double& f, Bound b, std::string_view u) {
      out.push_back({std::string(k), f, std::string(u), b});
    }
    void optional_number(std::string_view k, std::optional<double>& f, Bound b,
                         std::string_view u) {
      out.push_back({std::string(k), f, std::string(u), b});
    }
    void integer(std::string_view, int&, int, int) {}
    void choice(std::string_view, std::string&, std::initializer_list<std::string_view>) {}
  } c;
  p.visit(c);
  return std::move(c.out);
}

// (key, value) of every declared number that has a value (a result file's "parameters").
template <class P>
std::vector<std::pair<std::string, double>> declared_values(const P& p) {
  std::vector<std::pair<std::string, double>> out;
  for (DeclaredField& f : declared_fields(p))
    if (f.value) out.emplace_back(std::move(f.key), *f.value);
  return out;
}

// (key, unit) of every declared number (a result file's "parameter_units").
template <class P>
std::vector<std::pair<std::string, std::string>> declared_units(const P& p) {
  std::vector<std::pair<std::string, std::string>> out;
  for (DeclaredField& f : declared_fields(p)) out.emplace_back(std::move(f.key), std::move(f.unit));
  return out;
}

// Throws ParameterError ("<prefix>.<key>", the value, the bound in words and its reason) for the
// first field of `p` outside its declared range (a number not finite or out of its bound, an
// integer out of [lo, hi], a choice not among its values): a parameter struct built in code is
// checked by the same declaration as one read from a configuration. A struct held in other units
// or shapes than its declaration (IdcGains: omega_n in rad/s) is checked as the declared struct
// it converts to, so its fields are named by their configuration keys.
template <class P>
void check_declared(P p, const std::string& prefix) {
  struct Checker {
    const std::string& prefix;
    void number(std::string_view k, double& f, Bound b, std::string_view) const {
      require_in_bound(prefix + "." + std::string(k), f, b);
    }
    void optional_number(std::string_view k, std::optional<double>& f, Bound b,
                         std::string_view u) const {
      if (f) number(k, *f, b, u);
    }
    void integer(std::string_view k, int& f, int lo, int hi) const {
      require_integer_in(prefix + "." + std::string(k), f, lo, hi);
    }
    void choice(std::string_view k, std::string& f,
                std::initializer_list<std::string_view> allowed) const {
      std::string list;
      for (std::string_view a : allowed) {
        if (f == a) return;
        list += (list.empty() ? "\"" : ", \"") + std::string(a) + "\"";
      }
      throw Error(prefix + "." + std::string(k) + ": \"" + f + "\" is not one of " + list);
    }
  } c{prefix};
  p.visit(c);
}

struct ControllerContext {
  MachinePtr model;                        // the controller's model (nominal, perturbed)
  MachinePtr truth;                        // the true machine (for bounds computed from it)
  const Trajectory* trajectory = nullptr;  // the desired motion (for bounds along it)
  double t_end = 2.0;                      // s
};

}  // namespace pkmlab
