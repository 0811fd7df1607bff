// What a controller is built from besides its own parameters, and the vocabulary of the
// parameter structs' visit() (docs/ARCHITECTURE.md, "Adding a controller").
//
// Every controller's parameter struct lists its fields once, for every reader and writer:
//   template <class V> void visit(V&& v) {
//     v.number("K", K, Bound::positive(1e7));                // a double in (0, 1e7]
//     v.optional_number("X_M", X_M, Bound::non_negative(1e6));  // std::optional<double>
//     v.integer("bound_samples", bound_samples, 2, 1000000); // an int in [lo, hi]
//     v.choice("bounds", bounds, {"paper1", "paper2", "computed"});  // a std::string
//   }
// The configuration reader, the gain optimisation and the robust design set and read fields by
// these keys; nothing re-serialises a section.
#pragma once

#include <string>

#include "core/machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

// The range of a numeric parameter: (lo, hi] when lo_open, else [lo, hi]. Every parameter has an
// upper limit too: a value beyond what the models are meant for is refused, not run.
struct Bound {
  double lo = 0, hi = 0;
  bool lo_open = true;
  static constexpr Bound positive(double hi) { return {0.0, hi, true}; }
  static constexpr Bound non_negative(double hi) { return {0.0, hi, false}; }
  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && v <= hi; }
};
// "must be positive (at most 1e+07)" and the like, for messages.
std::string bound_text(const Bound& b);

struct ControllerContext {
  MachinePtr model;                        // the controller's model (nominal, perturbed)
  MachinePtr truth;                        // the true machine (for bounds computed from it)
  const Trajectory* trajectory = nullptr;  // the desired motion (for bounds along it)
  double t_end = 2.0;                      // s
};

}  // namespace pkmlab
