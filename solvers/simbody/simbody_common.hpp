// What every machine's Simbody model needs alike: conversions, the sign of Simbody's prescribed
// forces, a prescribed actuator acceleration and scheduled actuator forces on any one-mobility
// mobiliser (the 3-PRC's sliders, the Delta's arm pins). Included only by the Simbody models'
// translation units, which are compiled without NDEBUG (docs/ARCHITECTURE.md).
#pragma once

// Debian's Simbody is built without NDEBUG and a header's layout depends on it: code including
// Simbody's headers with NDEBUG defined crashes in realizeTopology() (docs/ARCHITECTURE.md). CMake
// compiles the Simbody models with -UNDEBUG; this makes a mistake a build error, not a crash.
#ifdef NDEBUG
#error "Simbody-facing code must be compiled without NDEBUG (see docs/ARCHITECTURE.md)"
#endif

#include <Simbody.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab::simbody_common {

inline SimTK::Vec3 to_simtk(const Vec3& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Vec3 from_simtk(const SimTK::Vec3& v) { return Vec3(v[0], v[1], v[2]); }

// "[a, b, c]" (%.9g each) for a vector of any size (a pose, a velocity), for messages.
template <class V>
std::string vec_str(const V& v) {
  std::string out = "[";
  char buf[32];
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%s%.9g", k == 0 ? "" : ", ", double(v(k)));
    out += buf;
  }
  return out + "]";
}

inline double max_abs(const SimTK::Vector& v) {
  double m = 0;
  for (int k = 0; k < v.size(); ++k) m = std::max(m, std::abs(v[k]));
  return m;
}

// Simbody reports the generalised force that a prescribed motion needs with the opposite sign to
// the force applied (tau = -f_applied; tests/simbody/test_simbody_sign.cpp checks it on a single
// body and documents the convention; each machine's tests compare its inverse dynamics with the
// solved form that applies forces only).
inline constexpr double kPrescribedForceSign = -1.0;

// An actuated joint's acceleration udot, prescribed (Motion::Custom at acceleration level) from a
// value the model sets before each realisation. Disabled by default: only the inverse-dynamics
// state enables it.
class PrescribedAcceleration final : public SimTK::Motion::Custom::Implementation {
 public:
  explicit PrescribedAcceleration(const double* udot) : udot_(udot) {}
  Implementation* clone() const override { return new PrescribedAcceleration(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Acceleration;
  }
  void calcPrescribedAcceleration(const SimTK::State&, int nu, SimTK::Real* udot) const override {
    for (int k = 0; k < nu; ++k) udot[k] = *udot_;
  }

 private:
  const double* udot_;
};

// The actuators' forces (or torques) as a function of time, on the first `count` of the
// one-mobility mobilisers (open-loop runs on Simbody's integrator); nothing when no schedule is
// set.
template <class Mobilizer>
class ScheduledMobilityForces final : public SimTK::Force::Custom::Implementation {
 public:
  ScheduledMobilityForces(const SliderForceSchedule* schedule,
                          const std::array<Mobilizer, kMaxDof>* actuated, int count)
      : schedule_(schedule), actuated_(actuated), count_(count) {}
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
    if (!*schedule_) return;
    const JointVector f = (*schedule_)(state.getTime());
    for (int i = 0; i < count_; ++i)
      (*actuated_)[i].applyOneMobilityForce(state, 0, f(i), mobility_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  const SliderForceSchedule* schedule_;
  const std::array<Mobilizer, kMaxDof>* actuated_;
  int count_;
};

}  // namespace pkmlab::simbody_common
