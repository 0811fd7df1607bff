// The small ODE problems with closed-form solutions shared by the CVODE wrapper's tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/errors.hpp"
#include "solvers/cvode_integrator.hpp"

namespace pkmlab::cvode_test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---- problems ------------------------------------------------------------------------------

// x'' = -omega^2 x as x' = v, v' = -omega^2 x; x(0) = 1, v(0) = 0:
// x = cos(omega t), v = -omega sin(omega t).
struct Oscillator {
  double omega = 2.0;
};
inline void oscillator_rhs(void* ctx, double /*t*/, const double* y, double* ydot) {
  const double w = static_cast<const Oscillator*>(ctx)->omega;
  ydot[0] = y[1];
  ydot[1] = -w * w * y[0];
}

// y' = -k y, y(t0) = y0: y = y0 exp(-k (t - t0)). Records the largest t at which it was evaluated.
struct Decay {
  double k = 3.0;
  double t_max = -kInf;
  long calls = 0;
};
inline void decay_rhs(void* ctx, double t, const double* y, double* ydot) {
  auto* d = static_cast<Decay*>(ctx);
  d->t_max = std::max(d->t_max, t);
  ++d->calls;
  ydot[0] = -d->k * y[0];
}

// y' = y^2, y(0) = 1: y = 1 / (1 - t), which blows up at t = 1.
inline void blowup_rhs(void* /*ctx*/, double /*t*/, const double* y, double* ydot) {
  ydot[0] = y[0] * y[0];
}

struct CustomError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Decays like y' = -y, but throws on its (throw_at)-th call (0-based).
struct Thrower {
  long throw_at = 0;
  bool kinematics = false;  // throw pkmlab::KinematicsError instead of CustomError
  long calls = 0;
};
inline void throwing_rhs(void* ctx, double /*t*/, const double* y, double* ydot) {
  auto* th = static_cast<Thrower*>(ctx);
  if (th->calls++ == th->throw_at) {
    if (th->kinematics) {
      throw KinematicsError(KinematicsError::Kind::Singular, "leg 2 singular (test)");
    }
    throw CustomError("custom failure on call " + std::to_string(th->throw_at));
  }
  ydot[0] = -y[0];
}

// y' = -y until t = 0.5, then a non-finite derivative (NaN or +inf).
struct NonFinite {
  double bad = std::numeric_limits<double>::quiet_NaN();
};
inline void nonfinite_rhs(void* ctx, double t, const double* y, double* ydot) {
  ydot[0] = t < 0.5 ? -y[0] : static_cast<const NonFinite*>(ctx)->bad;
}

inline IntegratorOptions with_method(OdeMethod m, double rtol = 1e-8, double atol = 1e-10) {
  IntegratorOptions o;
  o.method = m;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

// After a reset to y(0) = 1, advance(t) returns t with y = exp(-t) within tol: the integrator
// runs y' = -y again (Decay with k = 1, or a Thrower that no longer throws).
inline void expect_unit_decay_after_reset(CvodeIntegrator& integ, double t, double tol) {
  const double y0 = 1.0;
  integ.reset(0.0, &y0);
  double y = 0.0;
  EXPECT_EQ(integ.advance(t, &y), t);
  EXPECT_NEAR(y, std::exp(-t), tol);
}

}  // namespace pkmlab::cvode_test
