// The 3-PRC's rigid-body prototype (docs/MODEL.md section 4) against a second formulation
// (Lagrange, by finite differences of its energies), against the simplified model for point-mass
// legs, and statics, for several leg centre-of-mass fractions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/errors.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/machines/prc3/rigid_body_model.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::prc3 {
namespace {

using testing::rel_err;

RigidBodyModel rods() { return RigidBodyModel::uniform_rods(Masses{}, 0.4, 9.807); }

// The paper's machine (Table 1) with the prototype rb (its masses are Table 1's too): the
// Machine interface's inverse and forward dynamics of the prototype.
std::shared_ptr<const Prc3Machine> machine_with(const RigidBodyModel& rb) {
  return Prc3Machine::make(MachineParams{}, rb, SimplifiedModel{});
}

// Legs of two point masses at w equal the simplified model (consistent reading) to round-off.
TEST(RigidBodyModel, PointMassLegsEqualTheSimplifiedModel) {
  const Geometry g = testing::paper_geometry();
  testing::RandomStates rs(20);
  double worst = 0;
  for (double w : {0.0, 0.25, 0.5, 0.58, 0.8, 1.0}) {
    const RigidBodyModel rb = RigidBodyModel::point_mass_legs(Masses{}, w, 0.4, 9.807);
    SimplifiedModel sm;
    sm.mass_factor_w = w;
    for (int k = 0; k < 40; ++k) {
      State s;
      compute_kinematics(g, rs.position(g), s);
      const Vec3 xdot = rs.vector(0.3);
      RigidBodyDynamics r;
      rigid_body_dynamics(g, rb, s, xdot, r);
      TaskSpaceDynamics d;
      task_space_dynamics(g, sm, s, xdot, d);
      worst = std::max(worst, rel_err(r.M, d.M));
      worst = std::max(worst, rel_err(r.h, Vec3(d.C * xdot + d.G)));
    }
  }
  EXPECT_LT(worst, 1e-13);
}

// Lagrange's equations by finite differences of T and V:
//   M x_ddot + h = d/dt (dT/dx_dot) - dT/dx + dV/dx, so with T = x_dot^T M x_dot / 2,
//   h(x, x_dot) = M_dot x_dot - d/dx (x_dot^T M x_dot / 2) + grad V.
TEST(RigidBodyModel, KaneEqualsLagrangeByFiniteDifferences) {
  const Geometry g = testing::paper_geometry();
  testing::RandomStates rs(21);
  RigidBodyModel rb = rods();
  double worst_M = 0, worst_h = 0;
  for (int k = 0; k < 60; ++k) {
    rb.leg_com_fraction = 0.1 + 0.8 * (k % 7) / 6.0;
    const Vec3 p = rs.position(g), xdot = rs.vector(0.3);
    State s;
    compute_kinematics(g, p, s);
    RigidBodyDynamics d;
    rigid_body_dynamics(g, rb, s, xdot, d);
    // M from the kinetic energy computed body by body: T(x_dot) is a quadratic form.
    const Mat3 M_fd = testing::jacobian(
        [&](const Vec3& v) {
          return testing::gradient([&](const Vec3& u) { return kinetic_energy(g, rb, s, u); }, v,
                                   1e-3);
        },
        xdot, 1e-3);
    worst_M = std::max(worst_M, rel_err(M_fd, d.M));
    auto state_at = [&](const Vec3& x) {
      State st;
      compute_kinematics(g, x, st);
      return st;
    };
    auto M_at = [&](const Vec3& x) {
      RigidBodyDynamics dd;
      rigid_body_dynamics(g, rb, state_at(x), xdot, dd);
      return Mat3(dd.M);
    };
    const Mat3 Mdot =
        testing::central_diff<Mat3>([&](double t) { return M_at(p + t * xdot); }, 1e-6);
    const Vec3 dTdx = testing::gradient(
        [&](const Vec3& x) { return kinetic_energy(g, rb, state_at(x), xdot); }, p, 1e-6);
    const Vec3 gradV = testing::gradient(
        [&](const Vec3& x) { return potential_energy(g, rb, state_at(x)); }, p, 1e-6);
    const Vec3 h_lagrange = Mdot * xdot - dTdx + gradV;
    worst_h = std::max(worst_h, rel_err(h_lagrange, d.h));
  }
  EXPECT_LT(worst_M, 1e-9) << "M against the Hessian of T";
  EXPECT_LT(worst_h, 1e-7) << "h against Lagrange by finite differences";
}

// Static force at home, by hand (see test_prc3_simplified_model.cpp): with the leg's centre of mass
// at fraction c, gravity splits the leg as (1 - c) on the slider and c on the platform.
TEST(RigidBodyModel, StaticForceAtHomeMatchesHandDerivation) {
  const Geometry g = testing::paper_geometry();
  State s;
  compute_kinematics(g, g.home(), s);
  const double a = 0.336, b = 0.152, l = 0.4, gr = 9.807, al = kPi / 6;
  const double h0 = std::sqrt(l * l - (a - b) * (a - b));
  const double lambda = ((b - a) * std::cos(al) - h0 * std::sin(al)) / l;
  for (double c : {0.0, 0.3, 0.5, 1.0}) {
    RigidBodyModel rb = rods();
    rb.leg_com_fraction = c;
    const Vec3 f = machine_with(rb)->prototype_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
    const double m_s = 1.297 + (1 - c) * 0.906, m_p = 3.982 + 3 * c * 0.906;
    const double expected = -m_s * gr * std::sin(al) + m_p * gr * l * lambda / (3 * h0);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f(i), expected, 1e-12);
  }
  const Vec3 f = machine_with(rods())->prototype_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(f(0), -25.14, 0.005);  // MODEL.md section 3
}

TEST(RigidBodyModel, ForwardDynamicsInvertsInverseDynamics) {
  testing::expect_forward_inverts_inverse(*machine_with(rods()),
                                          &Machine::prototype_inverse_dynamics,
                                          &Machine::prototype_forward_dynamics, 22, 50);
}

TEST(RigidBodyModel, RejectsNonPhysicalLegs) {
  RigidBodyModel rb = rods();
  rb.leg_com_fraction = 1.2;
  EXPECT_THROW(rb.validate(), ParameterError);
  rb = rods();
  rb.leg_inertia = -1e-3;
  try {
    rb.validate();
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "prototype.leg_inertia");
  }
}

}  // namespace
}  // namespace pkmlab::prc3
