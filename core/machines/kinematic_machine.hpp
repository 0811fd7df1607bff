// What every machine's adapter to the Machine interface does alike: its own kinematic state type
// behind KinematicState, and the kinematic methods forwarded to the machine's free functions
// (compute_kinematics, inverse_kinematics, forward_kinematics, jdot_times_xdot, jdot,
// singularity_measures of its namespace, found by argument-dependent lookup on its Geometry and
// State). A machine derives from KinematicMachine<itself, its State> and provides geometry(); its
// State is a FixedKinematicState (its own algorithms in fixed-size types, the interface's in the
// machine's dimensions).
#pragma once

#include <memory>
#include <string>

#include "core/errors.hpp"
#include "core/machine.hpp"

namespace pkmlab {

// The calls by argument-dependent lookup (from a class scope, a member of the same name would
// hide the machine's free function).
namespace machine_functions {
template <class G, class S>
void kinematics(const G& g, const Vec3& p, S& s, const SingularityLimits& limits) {
  compute_kinematics(g, p, s, limits);
}
template <class G>
Vec3 ik(const G& g, const Vec3& p) {
  return inverse_kinematics(g, p);
}
template <class G>
FkResult fk(const G& g, const Vec3& q, const Vec3& guess, const FkOptions& options) {
  return forward_kinematics(g, q, guess, options);
}
template <class G, class S>
Vec3 jdot_xdot(const G& g, const S& s, const Vec3& xdot) {
  return jdot_times_xdot(g, s, xdot);
}
template <class G, class S>
Mat3 jdot_matrix(const G& g, const S& s, const Vec3& xdot) {
  return jdot(g, s, xdot);
}
template <class S>
SingularityMeasures singularities(const S& s) {
  return singularity_measures(s);
}
}  // namespace machine_functions

template <class Derived, class State>
class KinematicMachine : public Machine {
 public:
  // The machine's part of a kinematic state (one created by this machine: require_same_type
  // guards the places that mix machines). No NDEBUG-dependent check here: the Simbody models'
  // translation units are compiled without NDEBUG, and an inline body that differs between
  // translation units would be two definitions of one function.
  static const State& state(const KinematicState& s) { return static_cast<const State&>(s); }
  static State& state(KinematicState& s) {
    return const_cast<State&>(state(static_cast<const KinematicState&>(s)));
  }

  std::unique_ptr<KinematicState> create_state() const override {
    return std::make_unique<State>();
  }
  void kinematics(const TaskPose& p, KinematicState& s,
                  const SingularityLimits& limits) const override {
    machine_functions::kinematics(geom(), p, state(s), limits);
  }
  JointVector inverse_kinematics(const TaskPose& p) const override {
    return machine_functions::ik(geom(), p);
  }
  FkResult forward_kinematics(const JointVector& q, const TaskPose& guess,
                              const FkOptions& options) const override {
    return machine_functions::fk(geom(), q, guess, options);
  }
  JointVector jdot_times_xdot(const KinematicState& s, const TaskVector& xdot) const override {
    return machine_functions::jdot_xdot(geom(), state(s), xdot);
  }
  Jacobian jdot(const KinematicState& s, const TaskVector& xdot) const override {
    return machine_functions::jdot_matrix(geom(), state(s), xdot);
  }
  SingularityMeasures singularity_measures(const KinematicState& s) const override {
    return machine_functions::singularities(state(s));
  }

 protected:
  using Machine::Machine;

 private:
  const auto& geom() const { return static_cast<const Derived&>(*this).geometry(); }
};

}  // namespace pkmlab
