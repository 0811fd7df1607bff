// A machine's parameters, named as in a configuration file ("masses.m_p", "machine.l"): the
// machine declares them (ParameterSpec: unit, default, kind, how uncertainty studies may draw
// them), the configuration reader fills a ParameterSet from them, and the machine is built from
// the set. Generic code (the reader, the controllers' perturbed model, Monte Carlo, the Python
// bindings) works on any machine's parameters through these two types alone.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace pkmlab {

enum class ParameterKind {
  Geometry,  // lengths and angles
  Mass,      // kg: scaled by the controllers' uncertainty factor
  Inertia,   // kg m^2: scaled with the masses
  Fraction,  // dimensionless in [0, 1] (a centre-of-mass fraction)
  Gravity,   // m/s^2
  Model,     // a parameter of the simplified model (w)
  Choice,    // one of `choices`; the value is its index
};

// How a Monte-Carlo study may draw a parameter ([vary.<vary_key>]).
enum class DrawMode {
  None,      // not drawn
  Relative,  // true value = nominal (1 + delta); delta drawn in percent
  Absolute,  // the value itself is drawn
};

struct ParameterSpec {
  std::string name;  // "section.key" of the configuration file
  std::string unit;  // "m", "kg", "kg m^2", "deg", "m/s^2", "" (dimensionless or a choice)
  ParameterKind kind = ParameterKind::Geometry;
  double default_value = 0;  // NaN: derived from the others by the machine (derived_keyword)
  std::string description;
  std::vector<std::string> choices;  // kind Choice: the accepted words, value = index
  std::string derived_keyword;       // e.g. "rod": the file may name the derived default
  // The range the models are meant for ((lower, upper] when lower_open): a value outside is
  // refused with range_reason, never run.
  double lower = -1e300, upper = 1e300;
  bool lower_open = false;
  std::string range_reason;
  // Uncertainty studies.
  DrawMode draw = DrawMode::None;
  std::string vary_key;      // [vary.<vary_key>] of a study file, e.g. "m_p"
  std::uint64_t stream = 0;  // the trial stream purpose (unique per machine, never reused)
  std::string scales_with;   // an Inertia drawn relatively first scales with this mass
  std::string column;        // its column in trials.csv ("m_p_kg")
  std::string label;         // how a study's report names it ("m_p (true platform mass)")
};

using ParameterSpecs = std::vector<ParameterSpec>;

// Values for a machine's specs, in the specs' order.
class ParameterSet {
 public:
  ParameterSet() = default;
  // Every value at its default (derived ones NaN).
  explicit ParameterSet(std::shared_ptr<const ParameterSpecs> specs);

  const ParameterSpecs& specs() const { return *specs_; }
  const std::shared_ptr<const ParameterSpecs>& specs_ptr() const { return specs_; }
  std::size_t size() const { return values_.size(); }
  const std::vector<double>& values() const { return values_; }

  bool contains(std::string_view name) const;
  // Throws Error naming the parameter and listing the known ones for an unknown name.
  std::size_t index(std::string_view name) const;
  double operator[](std::string_view name) const { return values_[index(name)]; }
  double at(std::size_t i) const { return values_.at(i); }
  void set(std::string_view name, double value) { values_[index(name)] = value; }
  void set(std::size_t i, double value) { values_.at(i) = value; }
  // A Choice parameter's word.
  const std::string& choice(std::string_view name) const;

 private:
  std::shared_ptr<const ParameterSpecs> specs_;
  std::vector<double> values_;
};

inline bool is_derived(double v) { return std::isnan(v); }

// Throws ParameterError (field = the parameter's name) for the first value outside its spec's
// range: "must lie in (0, 1000] kg: <range_reason>". Derived (NaN) values and choices are skipped.
void check_parameter_ranges(const ParameterSet& p);

// Bodies whose masses differ by more than 1e4 make the models' matrices ill-conditioned: throws
// ParameterError at the lightest body, naming the heaviest as the related field (a
// configuration reports whichever of the two the user wrote): "masses.m_p = 3.982 kg is more
// than 1e4 times masses.m_s = 0.0001 kg ...".
struct NamedMass {
  const char* field;
  double kg;
};
void check_mass_ratio(std::initializer_list<NamedMass> bodies);

}  // namespace pkmlab
