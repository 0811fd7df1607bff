// CVODE 6.4 wrapper: see cvode_integrator.hpp for the contract.
#include "solvers/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <type_traits>
#include <utility>

#include "solvers/small_vector_ops.hpp"

static_assert(std::is_same_v<sunrealtype, double>,
              "pkmlab's CVODE wrapper copies double arrays: SUNDIALS must use double precision");

namespace pkmlab {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// CVodeGetReturnFlagName / CVodeGetLinReturnFlagName return malloc'ed memory: free it.
std::string flag_name(int flag, bool linear_solver) {
  std::unique_ptr<char, decltype(&std::free)> name(
      linear_solver ? CVodeGetLinReturnFlagName(flag) : CVodeGetReturnFlagName(flag), &std::free);
  return name ? std::string(name.get()) : std::string("unknown flag");
}

}  // namespace

CvodeError::CvodeError(std::string what, int flag, double t) : Error(what), flag_(flag), t_(t) {}

struct CvodeIntegrator::Impl {
  // What CVODE may currently hold as stop time. CVODE 6.4 has no CVodeClearStopTime, keeps the
  // stop time across CVodeReInit and drops it after returning at it: a stop time is "cleared" by
  // setting it to +-infinity in the direction of integration.
  enum class CvStop { None, Finite, PlusInf, MinusInf };

  int n = 0;
  RhsFn rhs = nullptr;
  void* rhs_ctx = nullptr;
  IntegratorOptions opt;

  SUNContext sunctx = nullptr;
  N_Vector y = nullptr;    // y0 of CVodeInit/ReInit and yout of every CVode call: the state at t
  N_Vector dky = nullptr;  // scratch for dense_output()
  void* mem = nullptr;
  SUNMatrix A = nullptr;             // BDF
  SUNLinearSolver LS = nullptr;      // BDF
  SUNNonlinearSolver NLS = nullptr;  // Adams

  bool initialized = false;  // CVodeInit done
  bool configured = false;   // tolerances and solver attached (after CVodeInit)
  double t = kNaN;           // time of the state in y
  bool has_tstop = false;
  double tstop = 0.0;
  CvStop cv_stop = CvStop::None;

  IntegratorStats done;  // CVODE's counters of finished runs (added up before each CVodeReInit)
  long rhs_calls = 0;    // own count over all runs
  long warnings = 0;

  // Filled by the C callbacks, which must not throw or allocate.
  std::exception_ptr pending;  // exception thrown by the user's right-hand side
  bool rhs_failed = false;     // latched until the next advance()/step()
  bool rhs_nonfinite = false;
  char rhs_reason[256] = {};
  char last_error[1024] = {};
  char last_warning[1024] = {};

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // Order: CVODE memory, then the solvers, matrix and vectors it used, the context last.
  ~Impl() {
    if (mem != nullptr) CVodeFree(&mem);
    if (LS != nullptr) SUNLinSolFree(LS);
    if (NLS != nullptr) SUNNonlinSolFree(NLS);
    if (A != nullptr) SUNMatDestroy(A);
    if (dky != nullptr) N_VDestroy(dky);
    if (y != nullptr) N_VDestroy(y);
    if (sunctx != nullptr) SUNContext_Free(&sunctx);
  }

  double* ydata() const { return N_VGetArrayPointer(y); }

  // ---- C callbacks: never let an exception out --------------------------------------------
  // Once the user's function has failed (thrown, or returned a non-finite ydot), every further
  // call fails at once without calling it again: CVODE 6.4's fixed-point solver (Adams) treats
  // an unrecoverable right-hand-side failure as a recoverable convergence failure and retries
  // with smaller steps; with the latch it gives up after its 10 convergence failures
  // (CV_CONV_FAILURE) instead of creeping toward the bad point for max_steps steps.
  static int rhs_cb(sunrealtype tt, N_Vector yv, N_Vector ydotv, void* user_data) noexcept {
    auto* self = static_cast<Impl*>(user_data);
    if (self->rhs_failed) return -1;
    ++self->rhs_calls;
    double* ydot = N_VGetArrayPointer(ydotv);
    try {
      self->rhs(self->rhs_ctx, tt, N_VGetArrayPointer(yv), ydot);
    } catch (...) {
      self->pending = std::current_exception();
      self->rhs_failed = true;
      return -1;  // unrecoverable
    }
    for (int i = 0; i < self->n; ++i) {
      if (!std::isfinite(ydot[i])) {
        self->rhs_failed = true;
        self->rhs_nonfinite = true;
        std::snprintf(self->rhs_reason, sizeof self->rhs_reason,
                      "right-hand side returned a non-finite derivative at t=%.17g (ydot[%d] = %g)",
                      tt, i, ydot[i]);
        return -1;
      }
    }
    return 0;
  }

  // Replaces CVODE's printing to stderr: keeps the last error and the last warning.
  static void err_cb(int code, const char* /*module*/, const char* function, char* msg,
                     void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    const char* fn = function != nullptr ? function : "?";
    const char* text = msg != nullptr ? msg : "";
    if (code == CV_WARNING) {
      ++self->warnings;
      std::snprintf(self->last_warning, sizeof self->last_warning, "%s: %s", fn, text);
    } else {
      std::snprintf(self->last_error, sizeof self->last_error, "%s: %s", fn, text);
    }
  }

  // ---- errors -------------------------------------------------------------------------------
  [[noreturn]] void invalid(const std::string& what) const {
    throw CvodeError("CvodeIntegrator: " + what, CV_ILL_INPUT, t);
  }

  std::string cvode_said() const {
    return last_error[0] != '\0' ? std::string("; CVODE: ") + last_error : std::string();
  }

  std::string state_norm() const {
    if (y == nullptr) return "n/a";
    const double* v = ydata();
    double norm = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(v[i])) return "non-finite";
      norm = std::max(norm, std::fabs(v[i]));
    }
    return num(norm);
  }

  // A CVODE set-up / query call that returned an error.
  [[noreturn]] void fail_call(const char* call, int flag, bool linear_solver) const {
    std::string what = std::string("CvodeIntegrator: ") + call +
                       " failed: " + flag_name(flag, linear_solver) + " (flag " +
                       std::to_string(flag) + ")";
    if (std::isfinite(t)) what += " at t = " + num(t) + ", |y|_inf = " + state_norm();
    throw CvodeError(what + cvode_said(), flag, t);
  }

  void check(int flag, const char* call) const {
    if (flag != CV_SUCCESS) fail_call(call, flag, false);
  }
  void check_ls(int flag, const char* call) const {
    if (flag != CVLS_SUCCESS) fail_call(call, flag, true);
  }

  // A failed CVode call. A non-finite derivative is reported as CV_RHSFUNC_FAIL whatever CVODE
  // returned (CV_RHSFUNC_FAIL for BDF's Newton iteration, CV_LSETUP_FAIL if it occurred in the
  // difference-quotient Jacobian, CV_CONV_FAILURE for Adams' fixed-point iteration).
  [[noreturn]] void fail_integration(const char* caller, int flag, double tout) const {
    std::string what = std::string("CvodeIntegrator::") + caller + ": ";
    int reported = flag;
    if (rhs_nonfinite) {
      reported = CV_RHSFUNC_FAIL;
      what += std::string(rhs_reason) + ", reported as " + flag_name(reported, false) + " (flag " +
              std::to_string(reported) + "); ";
    }
    what += "CVode returned " + flag_name(flag, false) + " (flag " + std::to_string(flag) +
            ") at t = " + num(t) + " toward tout = " + num(tout) + ", |y|_inf = " + state_norm();
    throw CvodeError(what + cvode_said(), reported, t);
  }

  // ---- statistics ---------------------------------------------------------------------------
  // CVODE's counters of the current run.
  IntegratorStats run_stats() const {
    IntegratorStats s;
    if (!initialized) return s;
    check(CVodeGetNumSteps(mem, &s.steps), "CVodeGetNumSteps");
    check(CVodeGetNumErrTestFails(mem, &s.error_test_fails), "CVodeGetNumErrTestFails");
    check(CVodeGetNumNonlinSolvConvFails(mem, &s.nonlin_conv_fails),
          "CVodeGetNumNonlinSolvConvFails");
    if (LS != nullptr && configured) {
      // CVodeReInit resets the integrator's counters at once, but the linear solver's only when
      // CVode first runs after it (before the first right-hand-side call): until then they still
      // hold the previous run's values, which are already in `done`.
      long nfe = 0;
      check(CVodeGetNumRhsEvals(mem, &nfe), "CVodeGetNumRhsEvals");
      if (nfe > 0) check_ls(CVodeGetNumJacEvals(mem, &s.jac_evals), "CVodeGetNumJacEvals");
    }
    return s;
  }

  // ---- stop time ----------------------------------------------------------------------------
  void sync_stop_time(int dir) {
    if (has_tstop) {
      // Re-applied before every call: CVODE drops a stop time once it has returned at it.
      check(CVodeSetStopTime(mem, tstop), "CVodeSetStopTime");
      cv_stop = CvStop::Finite;
    } else if (cv_stop == CvStop::Finite || (cv_stop == CvStop::PlusInf && dir < 0) ||
               (cv_stop == CvStop::MinusInf && dir > 0)) {
      check(CVodeSetStopTime(mem, dir > 0 ? kInf : -kInf), "CVodeSetStopTime (clear)");
      cv_stop = dir > 0 ? CvStop::PlusInf : CvStop::MinusInf;
    }
  }

  // ---- integration --------------------------------------------------------------------------
  double integrate(double tout, double* yout, int itask, const char* caller) {
    last_error[0] = '\0';
    if (yout == nullptr) invalid(std::string(caller) + ": y is null");
    if (!std::isfinite(tout))
      invalid(std::string(caller) + ": tout = " + num(tout) + " is not finite");
    if (!configured) invalid(std::string(caller) + " called before reset()");

    // Never hand CVODE a tout beyond the stop time: its initial-step estimate and its CV_NORMAL
    // overshoot then stay within [t, tstop].
    double target = tout;
    if (has_tstop && (tstop - t) * (tout - t) >= 0.0 && (tout - tstop) * (tout - t) > 0.0) {
      target = tstop;
    }
    if (target == t) {  // nothing to integrate (also: already at the stop time)
      std::copy_n(ydata(), n, yout);
      return t;
    }
    sync_stop_time(target > t ? 1 : -1);

    pending = nullptr;
    rhs_failed = false;
    rhs_nonfinite = false;
    sunrealtype tret = t;
    const int flag = CVode(mem, target, y, &tret, itask);
    t = tret;  // on failure CVODE leaves tret and y at the last step it completed
    if (pending) std::rethrow_exception(std::exchange(pending, nullptr));
    if (flag < 0 || rhs_nonfinite) {
      fail_integration(caller, flag < 0 ? flag : CV_RHSFUNC_FAIL, target);
    }
    std::copy_n(ydata(), n, yout);
    return tret;
  }
};

// ------------------------------------------------------------------------------------------------

CvodeIntegrator::CvodeIntegrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;  // on a throw below, ~Impl frees whatever was created
  if (n < 1) m.invalid("the state size n = " + std::to_string(n) + " must be >= 1");
  if (rhs == nullptr) m.invalid("the right-hand side is null");
  if (opt.method != OdeMethod::Bdf && opt.method != OdeMethod::Adams) m.invalid("unknown method");
  if (!(std::isfinite(opt.rtol) && opt.rtol >= 0.0))
    m.invalid("rtol = " + num(opt.rtol) + " must be finite and >= 0");
  if (!(std::isfinite(opt.atol) && opt.atol >= 0.0))
    m.invalid("atol = " + num(opt.atol) + " must be finite and >= 0");
  if (opt.rtol == 0.0 && opt.atol == 0.0) m.invalid("rtol and atol are both 0");
  if (opt.max_steps == 0) m.invalid("max_steps = 0 (CVODE would use 500; use < 0 for no limit)");
  if (!(std::isfinite(opt.max_step) && opt.max_step >= 0.0))
    m.invalid("max_step = " + num(opt.max_step) + " must be finite and >= 0 (0 = unlimited)");
  if (!std::isfinite(opt.initial_step))
    m.invalid("initial_step = " + num(opt.initial_step) + " is not finite");
  if (opt.max_order < 0) m.invalid("max_order = " + std::to_string(opt.max_order) + " < 0");

  m.n = n;
  m.rhs = rhs;
  m.rhs_ctx = ctx;
  m.opt = opt;

  const int rc = SUNContext_Create(nullptr, &m.sunctx);
  if (rc != 0 || m.sunctx == nullptr) {
    throw CvodeError("CvodeIntegrator: SUNContext_Create failed (code " + std::to_string(rc) + ")",
                     CV_MEM_FAIL, kNaN);
  }
  m.y = N_VNew_Serial(n, m.sunctx);
  m.dky = N_VNew_Serial(n, m.sunctx);
  if (m.y == nullptr || m.dky == nullptr) {
    throw CvodeError("CvodeIntegrator: N_VNew_Serial failed (n = " + std::to_string(n) + ")",
                     CV_MEM_FAIL, kNaN);
  }
  // Fused vector operations: CVODE's interpolation and prediction call N_VLinearCombination,
  // which without them falls back to one N_VLinearSum per term (measured: a third of a
  // closed-loop run's instructions went there for this 6-state problem).
  if (N_VEnableFusedOps_Serial(m.y, SUNTRUE) != 0 || N_VEnableFusedOps_Serial(m.dky, SUNTRUE) != 0)
    throw CvodeError("CvodeIntegrator: N_VEnableFusedOps_Serial failed", CV_MEM_FAIL, kNaN);
  if (opt.small_vector_ops && !(use_small_vector_ops(m.y) && use_small_vector_ops(m.dky)))
    throw CvodeError("CvodeIntegrator: use_small_vector_ops failed", CV_MEM_FAIL, kNaN);
  N_VConst(0.0, m.y);
  m.mem = CVodeCreate(opt.method == OdeMethod::Bdf ? CV_BDF : CV_ADAMS, m.sunctx);
  if (m.mem == nullptr) throw CvodeError("CvodeIntegrator: CVodeCreate failed", CV_MEM_FAIL, kNaN);

  m.check(CVodeSetErrHandlerFn(m.mem, &Impl::err_cb, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  m.check(CVodeSetMaxNumSteps(m.mem, opt.max_steps), "CVodeSetMaxNumSteps");
  if (opt.max_step > 0.0) m.check(CVodeSetMaxStep(m.mem, opt.max_step), "CVodeSetMaxStep");
  if (opt.initial_step != 0.0)
    m.check(CVodeSetInitStep(m.mem, opt.initial_step), "CVodeSetInitStep");
  if (opt.max_order > 0) m.check(CVodeSetMaxOrd(m.mem, opt.max_order), "CVodeSetMaxOrd");

  if (opt.method == OdeMethod::Bdf) {
    m.A = SUNDenseMatrix(n, n, m.sunctx);
    if (m.A == nullptr)
      throw CvodeError("CvodeIntegrator: SUNDenseMatrix failed", CV_MEM_FAIL, kNaN);
    m.LS = SUNLinSol_Dense(m.y, m.A, m.sunctx);
    if (m.LS == nullptr)
      throw CvodeError("CvodeIntegrator: SUNLinSol_Dense failed", CV_MEM_FAIL, kNaN);
  } else {
    m.NLS = SUNNonlinSol_FixedPoint(m.y, 0, m.sunctx);
    if (m.NLS == nullptr) {
      throw CvodeError("CvodeIntegrator: SUNNonlinSol_FixedPoint failed", CV_MEM_FAIL, kNaN);
    }
  }
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

CvodeIntegrator::Impl& CvodeIntegrator::impl(const char* caller) const {
  if (!impl_) {
    throw CvodeError(std::string("CvodeIntegrator::") + caller + ": the integrator was moved from",
                     CV_MEM_NULL, kNaN);
  }
  return *impl_;
}

void CvodeIntegrator::set_rhs(RhsFn rhs, void* ctx) {
  Impl& m = impl("set_rhs");
  if (rhs == nullptr) m.invalid("set_rhs: the right-hand side is null");
  m.rhs = rhs;
  m.rhs_ctx = ctx;
}

void CvodeIntegrator::reset(double t0, const double* y0) {
  Impl& m = impl("reset");
  m.last_error[0] = '\0';
  if (y0 == nullptr) m.invalid("reset: y0 is null");
  if (!std::isfinite(t0)) m.invalid("reset: t0 = " + num(t0) + " is not finite");
  for (int i = 0; i < m.n; ++i) {
    if (!std::isfinite(y0[i])) {
      m.invalid("reset: y0[" + std::to_string(i) + "] = " + num(y0[i]) + " is not finite");
    }
  }
  std::copy_n(y0, m.n, m.ydata());
  m.pending = nullptr;
  m.has_tstop = false;
  if (!m.initialized) {
    m.check(CVodeInit(m.mem, &Impl::rhs_cb, t0, m.y), "CVodeInit");
    m.initialized = true;
  } else {
    const IntegratorStats run = m.run_stats();
    m.check(CVodeReInit(m.mem, t0, m.y), "CVodeReInit");
    m.done.steps += run.steps;
    m.done.jac_evals += run.jac_evals;
    m.done.error_test_fails += run.error_test_fails;
    m.done.nonlin_conv_fails += run.nonlin_conv_fails;
    ++m.done.reinits;
  }
  m.t = t0;
  if (!m.configured) {
    m.check(CVodeSStolerances(m.mem, m.opt.rtol, m.opt.atol), "CVodeSStolerances");
    if (m.LS != nullptr) {
      m.check_ls(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
    } else {
      m.check(CVodeSetNonlinearSolver(m.mem, m.NLS), "CVodeSetNonlinearSolver");
    }
    m.configured = true;
  }
}

void CvodeIntegrator::set_stop_time(double tstop) {
  Impl& m = impl("set_stop_time");
  m.last_error[0] = '\0';
  if (!m.configured) m.invalid("set_stop_time called before reset() (reset clears the stop time)");
  if (!std::isfinite(tstop)) m.invalid("set_stop_time: tstop = " + num(tstop) + " is not finite");
  m.check(CVodeSetStopTime(m.mem, tstop), "CVodeSetStopTime");
  m.cv_stop = Impl::CvStop::Finite;
  m.has_tstop = true;
  m.tstop = tstop;
}

void CvodeIntegrator::clear_stop_time() {
  impl("clear_stop_time").has_tstop = false;  // CVODE's copy is neutralised before the next call
}

void CvodeIntegrator::set_max_step(double h) {
  Impl& m = impl("set_max_step");
  m.last_error[0] = '\0';
  if (!(std::isfinite(h) && h >= 0.0)) {
    m.invalid("set_max_step: h = " + num(h) + " must be finite and >= 0 (0 = unlimited)");
  }
  m.check(CVodeSetMaxStep(m.mem, h), "CVodeSetMaxStep");
  m.opt.max_step = h;
}

double CvodeIntegrator::advance(double tout, double* y) {
  return impl("advance").integrate(tout, y, CV_NORMAL, "advance");
}

double CvodeIntegrator::step(double tout, double* y) {
  return impl("step").integrate(tout, y, CV_ONE_STEP, "step");
}

void CvodeIntegrator::dense_output(double t, double* y) const {
  Impl& m = impl("dense_output");
  m.last_error[0] = '\0';
  if (y == nullptr) m.invalid("dense_output: y is null");
  if (!m.configured) m.invalid("dense_output called before reset()");
  if (t == m.t) {  // the state last returned (also valid before the first step)
    std::copy_n(m.ydata(), m.n, y);
    return;
  }
  const int flag = CVodeGetDky(m.mem, t, 0, m.dky);
  if (flag != CV_SUCCESS) {
    throw CvodeError("CvodeIntegrator::dense_output at t = " + num(t) +
                         " failed: " + flag_name(flag, false) + " (flag " + std::to_string(flag) +
                         "), current t = " + num(m.t) + m.cvode_said(),
                     flag, m.t);
  }
  std::copy_n(N_VGetArrayPointer(m.dky), m.n, y);
}

void CvodeIntegrator::derivative_output(double t, double* ydot, int k) const {
  Impl& m = impl("derivative_output");
  m.last_error[0] = '\0';
  if (ydot == nullptr) m.invalid("derivative_output: ydot is null");
  if (!m.configured) m.invalid("derivative_output called before reset()");
  const int flag = CVodeGetDky(m.mem, t, k, m.dky);
  if (flag != CV_SUCCESS) {
    throw CvodeError("CvodeIntegrator::derivative_output at t = " + num(t) +
                         " failed: " + flag_name(flag, false) + " (flag " + std::to_string(flag) +
                         "), current t = " + num(m.t) + m.cvode_said(),
                     flag, m.t);
  }
  std::copy_n(N_VGetArrayPointer(m.dky), m.n, ydot);
}

int CvodeIntegrator::last_order() const {
  Impl& m = impl("last_order");
  int q = 0;
  if (!m.configured || CVodeGetLastOrder(m.mem, &q) != CV_SUCCESS) return 0;
  return q;
}

IntegratorStats CvodeIntegrator::stats() const {
  const Impl& m = impl("stats");
  const IntegratorStats run = m.run_stats();
  IntegratorStats s = m.done;
  s.steps += run.steps;
  s.jac_evals += run.jac_evals;
  s.error_test_fails += run.error_test_fails;
  s.nonlin_conv_fails += run.nonlin_conv_fails;
  s.rhs_evals = m.rhs_calls;
  s.warnings = m.warnings;
  return s;
}

int CvodeIntegrator::size() const { return impl_ ? impl_->n : 0; }

double CvodeIntegrator::current_time() const { return impl("current_time").t; }

}  // namespace pkmlab
