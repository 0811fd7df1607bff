// A thin, safe C++ wrapper of SUNDIALS CVODE 6.4 (serial N_Vector, dense direct linear solver
// for BDF, fixed-point iteration for Adams).
//
// Safety guarantees:
//  - RAII: every SUNDIALS object is owned and freed in the right order (the SUNContext last).
//  - No C++ exception ever unwinds through CVODE's C frames: an exception thrown by the
//    right-hand side is caught in the C callback, CVODE is stopped, and the exception is
//    rethrown unchanged (same dynamic type) from advance()/step().
//  - Every CVODE failure becomes a CvodeError naming the CVODE flag, the time reached, the
//    state norm and CVODE's own message; CVODE prints nothing to stderr.
//  - No allocation per step: the state vector is reused; y is copied in and out.
//
// One integrator per thread; none of its methods (not even the const ones) may be called
// concurrently on the same object.
#pragma once

#include <memory>
#include <string>

#include "core/errors.hpp"

namespace pkmlab {

enum class OdeMethod { Bdf, Adams };

struct IntegratorOptions {
  OdeMethod method = OdeMethod::Bdf;  // Bdf: Newton + dense LU (stiff); Adams: fixed point
  double rtol = 1e-8;
  double atol = 1e-10;        // scalar absolute tolerance
  long max_steps = 100000;    // per advance()/step() call (CVodeSetMaxNumSteps; < 0: no limit)
  double max_step = 0.0;      // 0 = unlimited (CVodeSetMaxStep)
  double initial_step = 0.0;  // 0 = CVODE's choice
  int max_order = 0;          // 0 = method default (BDF 5, Adams 12)
  // The small-vector operations of small_vector_ops.hpp (bit-identical to NVECTOR_SERIAL's,
  // less overhead per call); false: SUNDIALS' serial operations, for comparison.
  bool small_vector_ops = true;
};

struct IntegratorStats {
  long steps = 0;      // internal steps taken
  long rhs_evals = 0;  // every call of the right-hand side, incl. the difference-quotient Jacobian
  long jac_evals = 0;  // Jacobian evaluations (BDF only; 0 for Adams)
  long error_test_fails = 0;
  long nonlin_conv_fails = 0;
  long reinits = 0;   // reset() calls after the first one (CVodeReInit)
  long warnings = 0;  // CVODE warnings (e.g. "t + h = t"), which are not printed
};

// Thrown on any CVODE failure and on invalid use of the wrapper. For failures during
// integration, what() contains the CVODE flag name and value, the time reached, the state
// norm and CVODE's last message; t() is the time reached (NaN if the integrator has no time yet).
class CvodeError : public Error {
 public:
  CvodeError(std::string what, int flag, double t);
  int flag() const { return flag_; }
  double t() const { return t_; }

 private:
  int flag_;
  double t_;
};

// Right-hand side ydot = f(t, y) as a plain function pointer and context (no std::function on the
// hot path). y and ydot have size() entries. It may throw; the exception reaches the caller of
// advance()/step() unchanged. A non-finite ydot ends the call with a CvodeError whose message
// says "non-finite" and whose flag() is CV_RHSFUNC_FAIL (-8). After either failure the function
// is not called again during that advance()/step().
using RhsFn = void (*)(void* ctx, double t, const double* y, double* ydot);

class CvodeIntegrator {
 public:
  // Creates the SUNDIALS objects and applies the options; throws CvodeError on invalid input.
  CvodeIntegrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& opt = {});
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  // A moved-from integrator may only be destroyed, assigned to, or asked its size() (0).
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;

  // Changes the problem; takes effect at the next right-hand-side call (normally followed by
  // reset(): the integration history belongs to the old right-hand side).
  void set_rhs(RhsFn rhs, void* ctx);

  // Starts a run at (t0, y0): the first call runs CVodeInit, later ones CVodeReInit (solvers and
  // options kept). Clears the stop time. Statistics accumulate across resets.
  void reset(double t0, const double* y0);

  // After reset() only. CVODE never steps past tstop (the right-hand side is never evaluated
  // beyond it) until clear_stop_time(), another set_stop_time() or reset(): advance()/step()
  // toward a tout beyond tstop return tstop exactly, also when called again at tstop.
  // Throws if CVODE has already stepped internally past tstop.
  void set_stop_time(double tstop);
  void clear_stop_time();

  // CVodeSetMaxStep; 0 = unlimited. Kept across resets.
  void set_max_step(double h);

  // Integrates to tout (CV_NORMAL, interpolated output) and copies the state into y (size()
  // doubles). Returns the time reached: tout, or the stop time if it lies before tout.
  // On failure throws (y untouched); current_time() is then the time CVODE reached. After
  // CV_TOO_MUCH_WORK the integration may be continued by calling advance() again.
  double advance(double tout, double* y);

  // One internal step toward tout (CV_ONE_STEP); returns the time reached and copies the state
  // into y. Without a stop time the step may end beyond tout (CVODE's one-step semantics).
  // advance() and step() return at once, without calling CVODE, when there is nothing to
  // integrate (tout == current_time(), or current_time() is the stop time and tout beyond it).
  double step(double tout, double* y);

  // State at t within the last internal step (CVodeGetDky, k = 0); throws CvodeError (CV_BAD_T)
  // outside it. Does not change the integrator's state.
  void dense_output(double t, double* y) const;
  // The k-th time derivative (k = 1: dy/dt) from CVODE's interpolant (CVodeGetDky) at t within
  // the last step; k must not exceed the current order.
  void derivative_output(double t, double* ydot, int k = 1) const;

  IntegratorStats stats() const;  // accumulated over all resets + the current run
  int last_order() const;         // the method order of the last step (CVodeGetLastOrder)
  int size() const;
  // Time of the state last returned (by reset/advance/step); CVODE's internal time may be
  // ahead of it after advance(). NaN before the first reset().
  double current_time() const;

 private:
  // All SUNDIALS state, on the heap so that CVODE's user-data pointer to it survives moves.
  struct Impl;
  Impl& impl(const char* caller) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkmlab
