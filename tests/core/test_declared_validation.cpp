// The controllers' parameter structs held in other units or shapes than their declaration
// (IdcGains, PdGravityGains, RidcBounds, RidcParams; docs/ARCHITECTURE.md, "Adding a controller")
// are validated by that declaration alone. Generated from the declaration: for every declared
// number the struct holds, the values just outside each end (the end itself where it is open, a
// step beyond it where it is closed), NaN and +-inf are refused naming "<section>.<key>" with the
// declared reason, and the values at or just inside each end and between them pass. The struct
// under test is built from the declared struct by the controllers' own conversions
// (IdcParams::gains, PdGravityConfig::resolve, RidcConfig::resolve), not by the one validate()
// uses. Then hand-written cases per struct, from the paper and docs/MODEL.md section 5.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/controllers/idc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/errors.hpp"
#include "tests/core/controller_fixtures.hpp"

namespace pkmlab {
namespace {

using testing::controller_model;
using testing::expect_parameter_error;
using testing::kOmegaN;

// P with its declared number `key` set to v.
template <class P>
P with_field(P p, const std::string& key, double v) {
  struct Setter {
    const std::string& target;
    double value;
    void number(std::string_view k, double& f, Bound, std::string_view) const {
      if (k == target) f = value;
    }
    void optional_number(std::string_view k, std::optional<double>& f, Bound,
                         std::string_view) const {
      if (k == target) f = value;
    }
    void integer(std::string_view, int&, int, int) const {}
    void choice(std::string_view, std::string&, std::initializer_list<std::string_view>) const {}
  } setter{key, v};
  p.visit(setter);
  return p;
}

// One step beyond or inside an end: a relative 1e-12 (at 0 the smallest normal number), far above
// the rounding of a unit conversion (Hz to rad/s and back) and far below any physical meaning.
double step_at(double end) {
  return std::max(std::abs(end) * 1e-12, std::numeric_limits<double>::min());
}

std::vector<double> outside(const Bound& b) {
  const double inf = std::numeric_limits<double>::infinity();
  return {b.lo_open ? b.lo : b.lo - step_at(b.lo), b.hi_open ? b.hi : b.hi + step_at(b.hi),
          std::numeric_limits<double>::quiet_NaN(), inf, -inf};
}

std::vector<double> inside(const Bound& b) {
  return {b.lo_open ? b.lo + step_at(b.lo) : b.lo, b.hi_open ? b.hi - step_at(b.hi) : b.hi,
          0.5 * (b.lo + b.hi)};
}

// For each declared number of D among `keys` (all of them when empty): `check` of D's defaults
// with that one field changed refuses every value outside its bound, naming "<prefix>.<key>"
// with the declared reason, and passes every value inside.
template <class D, class Check>
void expect_declared_ranges_enforced(const std::string& prefix,
                                     const std::vector<std::string>& keys, Check check) {
  const std::vector<DeclaredField> fields = declared_fields(D{});
  for (const std::string& k : keys)
    EXPECT_EQ(std::count_if(fields.begin(), fields.end(),
                            [&](const DeclaredField& f) { return f.key == k; }),
              1)
        << k << " is not declared";
  int checked = 0;
  for (const DeclaredField& f : fields) {
    if (!keys.empty() && std::find(keys.begin(), keys.end(), f.key) == keys.end()) continue;
    ++checked;
    SCOPED_TRACE(prefix + "." + f.key);
    for (const double v : outside(f.bound)) {
      try {
        check(with_field(D{}, f.key, v));
        ADD_FAILURE() << "accepted " << v;
      } catch (const ParameterError& e) {
        EXPECT_EQ(e.field(), prefix + "." + f.key) << e.what();
        EXPECT_NE(std::string(e.what()).find(bound_text(f.bound)), std::string::npos) << e.what();
      }
    }
    for (const double v : inside(f.bound))
      EXPECT_NO_THROW(check(with_field(D{}, f.key, v))) << "refused " << v;
  }
  EXPECT_GT(checked, 0);
}

// ---------------------------------------------------------------------------------------------
// Generated from the declarations

TEST(DeclaredValidation, IdcGainsByIdcParams) {
  expect_declared_ranges_enforced<IdcParams>("idc", {},
                                             [](const IdcParams& p) { p.gains().validate("idc"); });
}

// kp and kd are PdGravityGains' own; the IDC design they derive from (omega_n_hz, zeta) is
// refused by from_idc, under the same section.
TEST(DeclaredValidation, PdGravityGainsByPdGravityConfig) {
  const MachinePtr cm = controller_model();
  expect_declared_ranges_enforced<PdGravityConfig>(
      "pd_gravity", {}, [&](const PdGravityConfig& c) { c.resolve(*cm).validate("pd_gravity"); });
}

TEST(DeclaredValidation, RidcBoundsByRidcConfig) {
  expect_declared_ranges_enforced<RidcConfig>(
      "ridc", {"X_M", "alpha", "M_M", "Phi"},
      [](const RidcConfig& c) { c.resolve(ControllerContext{}).bounds.validate("ridc"); });
}

TEST(DeclaredValidation, RidcParamsByRidcConfig) {
  expect_declared_ranges_enforced<RidcConfig>(
      "ridc", {}, [](const RidcConfig& c) { c.resolve(ControllerContext{}).validate(); });
}

// ---------------------------------------------------------------------------------------------
// By hand

// Eqs. 26-31: e'' + 2 zeta omega_n e' + omega_n^2 e = 0 is asymptotically stable for zeta > 0
// only (zeta = 0: an undamped oscillation at omega_n). The paper's gains pass.
TEST(DeclaredValidation, IdcRefusesZetaZeroAndANegativeFrequency) {
  EXPECT_NO_THROW(IdcGains({kOmegaN, 1.0}).validate());
  try {
    IdcGains{kOmegaN, 0.0}.validate();
    ADD_FAILURE() << "zeta = 0 accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "idc.zeta");
    EXPECT_EQ(e.value(), 0.0);
    EXPECT_NE(std::string(e.what()).find("damping ratio: zeta <= 0 is not asymptotically stable"),
              std::string::npos)
        << e.what();
  }
  // omega_n = -18.8 rad/s is named by its key in Hz, with its value in Hz.
  try {
    IdcGains{-18.8, 1.0}.validate();
    ADD_FAILURE() << "omega_n < 0 accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "idc.omega_n_hz");
    EXPECT_NEAR(e.value(), -18.8 / (2 * kPi), 1e-15);
    EXPECT_NE(std::string(e.what()).find("natural frequency"), std::string::npos) << e.what();
  }
}

// MODEL.md 5.6: K_p = 2628 N/m, K_d = 279 N s/m at factor 1. Zero gains are gravity compensation
// alone (allowed: >= 0); a negative stiffness is not.
TEST(DeclaredValidation, PdGravityRefusesANegativeStiffness) {
  EXPECT_NO_THROW(PdGravityGains({2628.0, 279.0}).validate());
  EXPECT_NO_THROW(PdGravityGains({0.0, 0.0}).validate());
  expect_parameter_error([] { PdGravityGains{-2628.0, 279.0}.validate(); }, "pd_gravity.kp");
  expect_parameter_error([] { PdGravityGains{2628.0, -279.0}.validate(); }, "pd_gravity.kd");
}

// The paper's RIDC(1) bounds (Section 5.2: X_M = 1.24, alpha = 0.85, M_M = 0.23, Phi = 30.06)
// pass, and alpha = 0 (a perfect model); alpha = 1 makes rho = (...) / (1 - alpha) of Eq. 42
// infinite.
TEST(DeclaredValidation, RidcBoundsRefuseAlphaOne) {
  EXPECT_NO_THROW(RidcBounds({1.24, 0.85, 0.23, 30.06}).validate());
  EXPECT_NO_THROW(RidcBounds({1.24, 0.0, 0.23, 30.06}).validate());
  try {
    RidcBounds{1.24, 1.0, 0.23, 30.06}.validate();
    ADD_FAILURE() << "alpha = 1 accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "ridc.alpha");
    const std::string what = e.what();
    EXPECT_NE(what.find("must be >= 0 and less than 1"), std::string::npos) << what;
    EXPECT_NE(what.find("(1 - alpha) has no finite value"), std::string::npos) << what;
  }
}

// The paper's eps = 0.2 and P = diag{10} pass; P = 0 is not positive definite (A^T Q + Q A = -P
// then gives no Lyapunov function), eps = 0 divides by zero in Eq. 43's boundary layer.
TEST(DeclaredValidation, RidcParamsRefuseAZeroPAndAZeroBoundaryLayer) {
  RidcParams p;
  p.pd = IdcGains{kOmegaN, 1.0};
  p.bounds = RidcBounds{1.24, 0.85, 0.23, 30.06};
  p.eps = 0.2;
  p.P_scale = 10.0;
  EXPECT_NO_THROW(p.validate());
  RidcParams zero_p = p;
  zero_p.P_scale = 0.0;
  expect_parameter_error([&] { zero_p.validate(); }, "ridc.P_scale");
  RidcParams zero_eps = p;
  zero_eps.eps = 0.0;
  expect_parameter_error([&] { zero_eps.validate(); }, "ridc.eps");
  RidcParams zero_zeta = p;
  zero_zeta.pd.zeta = 0.0;
  expect_parameter_error([&] { zero_zeta.validate(); }, "ridc.zeta");
}

// The words of a bound: each end open or closed, and the reason after them.
TEST(DeclaredValidation, BoundTextSaysEachEndAndTheReason) {
  const Bound open_ends{1.0, 2.0, true, true}, closed = Bound{1.0, 2.0, false}.because("why");
  const Bound below_one = Bound::non_negative(1.0).upper_open();
  const Bound wide{-1e300, 1e300, false};
  EXPECT_EQ(bound_text(Bound::positive(10.0)), "must be positive and at most 10");
  EXPECT_EQ(bound_text(below_one), "must be >= 0 and less than 1");
  EXPECT_EQ(bound_text(open_ends), "must lie in (1, 2)");
  EXPECT_EQ(bound_text(closed), "must lie in [1, 2] (why)");
  EXPECT_TRUE(below_one.contains(0.0));
  EXPECT_FALSE(below_one.contains(1.0));
  EXPECT_FALSE(open_ends.contains(1.0));
  EXPECT_FALSE(open_ends.contains(2.0));
  EXPECT_TRUE(closed.contains(1.0));
  EXPECT_TRUE(closed.contains(2.0));
  EXPECT_FALSE(Bound::positive(1e300).contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(wide.contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(wide.contains(-std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace pkmlab
