// What a controller is built from besides its own parameters, and the vocabulary of the
// parameter structs' visit() (docs/ARCHITECTURE.md, "Adding a controller").
//
// Every controller's parameter struct lists its fields once, for every reader and writer:
//   template <class V> void visit(V&& v) {
//     v.number("K", K, Bound::Positive);                     // a double
//     v.optional_number("X_M", X_M, Bound::NonNegative);     // std::optional<double>
//     v.integer("bound_samples", bound_samples, 2, 1000000); // an int in [lo, hi]
//     v.choice("bounds", bounds, {"paper1", "paper2", "computed"});  // a std::string
//   }
// The configuration reader, the gain optimisation and the robust design set and read fields by
// these keys; nothing re-serialises a section.
#pragma once

#include "core/machine.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

enum class Bound { Positive, NonNegative, Any };

struct ControllerContext {
  MachinePtr model;                       // the controller's model (nominal, perturbed)
  MachinePtr truth;                       // the true machine (for bounds computed from it)
  const Trajectory* trajectory = nullptr; // the desired motion (for bounds along it)
  double t_end = 2.0;                     // s
};

}  // namespace pkmlab
