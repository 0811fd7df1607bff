// The simplified model and the rigid-body prototype of every registered machine against their
// structural properties and second formulations: M_x and M symmetric positive definite, the
// skew-symmetry of d/dt M_x - 2 C_x, the regressor, the lumped prototype equal to the simplified
// model, inverse and forward dynamics inverse to each other, the kinetic energy as the quadratic
// form of M, Lagrange's equations (finite differences of the energies) against the prototype's
// h, and gravity: the static forces are J^-T of the weights (the gradient of the potential
// energy, and -m gravity() for a payload on the platform).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/machine.hpp"
#include "core/machines/registry.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::for_states;
using testing::MachineState;
using testing::MachineStates;
using testing::rate_along;
using testing::rel_err;
using testing::worst_over_states;

class MachineDynamics : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr machine() const { return default_machine(GetParam()); }
};

TaskSpaceDynamics simplified(const Machine& m, const KinematicState& s, const Vec3& xdot) {
  TaskSpaceDynamics d;
  m.task_space_dynamics(s, xdot, d);
  return d;
}

RigidBodyDynamics prototype(const Machine& m, const KinematicState& s, const Vec3& xdot) {
  RigidBodyDynamics d;
  m.prototype_dynamics(s, xdot, d);
  return d;
}

double min_eigenvalue(const Mat3& M) {
  return Eigen::SelfAdjointEigenSolver<Mat3>(M).eigenvalues().minCoeff();
}

TEST_P(MachineDynamics, MassMatricesAreSymmetricPositiveDefinite) {
  const MachinePtr m = machine();
  for_states(MachineStates(*m, 10), 100, [&](const MachineState& st) {
    const TaskSpaceDynamics d = simplified(*m, *st.s, st.xdot);
    EXPECT_LT((d.M - d.M.transpose()).norm(), 1e-13 * d.M.norm());
    EXPECT_GT(min_eigenvalue(d.M), 0.0);
    const RigidBodyDynamics r = prototype(*m, *st.s, st.xdot);
    EXPECT_LT((r.M - r.M.transpose()).norm(), 1e-13 * r.M.norm());
    EXPECT_GT(min_eigenvalue(r.M), 0.0);
  });
}

// d/dt(M_x) - 2 C_x is skew-symmetric; d/dt(M_x) by central differences along p + t x_dot
// (finite-difference error ~1e-9 relative to ||C_x||).
TEST_P(MachineDynamics, MdotMinusTwoCIsSkewSymmetric) {
  const MachinePtr m = machine();
  const double worst = worst_over_states(MachineStates(*m, 11), 100, [&](const MachineState& st) {
    const Mat3 Mdot = rate_along<Mat3>(
        *m, st, [&](const KinematicState& at) { return simplified(*m, at, st.xdot).M; }, 1e-6);
    const TaskSpaceDynamics d = simplified(*m, *st.s, st.xdot);
    const Mat3 N = Mdot - 2.0 * d.C;
    return (N + N.transpose()).norm() / d.C.norm();
  });
  EXPECT_LT(worst, 1e-6) << "largest ||N + N^T|| / ||C_x||";
}

TEST_P(MachineDynamics, RegressorTimesThetaIsTheModel) {
  const MachinePtr m = machine();
  const ParamVector theta = m->theta();
  ASSERT_GE(theta.size(), 1);
  ASSERT_LE(theta.size(), kMaxModelParameters);
  EXPECT_EQ(m->theta_names().size(), static_cast<std::size_t>(theta.size()));
  Regressor Y;
  for_states(MachineStates(*m, 12), 100, [&](const MachineState& st, MachineStates& rs) {
    const Vec3 a = rs.vector(3.0), v = rs.velocity();
    m->regressor(*st.s, st.xdot, a, v, Y);
    ASSERT_EQ(Y.cols(), theta.size());  // (a failure here fails every state)
    const TaskSpaceDynamics d = simplified(*m, *st.s, st.xdot);
    const Vec3 lhs = Y * theta;
    const Vec3 rhs = d.M * a + d.C * v + d.G;
    EXPECT_LT(rel_err(lhs, rhs), 1e-13);
  });
}

// The lumped prototype (distal links as two point masses, fraction w at the platform end) is the
// prototype the simplified model describes exactly: its (M, h) equal (M_x, C_x x_dot + G_x) to
// round-off; its simplified model and its non-prototype parameters are the machine's.
TEST_P(MachineDynamics, LumpedPrototypeIsTheSimplifiedModel) {
  const MachinePtr m = machine();
  for (const MachinePtr& base : {m, m->with_masses_scaled(1.3)}) {
    const MachinePtr lumped = base->with_lumped_prototype();
    ASSERT_EQ(lumped->type(), base->type());
    const ParameterSet &p = base->parameters(), &q = lumped->parameters();
    ASSERT_EQ(p.size(), q.size());
    // (Within 4 ulps: a machine built from typed parts records an angle converted back to
    // degrees.)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const ParameterKind kind = p.specs()[i].kind;
      if (kind == ParameterKind::Fraction || kind == ParameterKind::Inertia) continue;
      EXPECT_DOUBLE_EQ(p.at(i), q.at(i)) << p.specs()[i].name;
    }
    const double worst =
        worst_over_states(MachineStates(*base, 13), 100, [&](const MachineState& st) {
          const TaskSpaceDynamics d = simplified(*base, *st.s, st.xdot);
          const TaskSpaceDynamics dl = simplified(*lumped, *st.s, st.xdot);
          EXPECT_EQ(dl.M, d.M);
          EXPECT_EQ(dl.C, d.C);
          EXPECT_EQ(dl.G, d.G);
          const RigidBodyDynamics r = prototype(*lumped, *st.s, st.xdot);
          return std::max(rel_err(r.M, d.M), rel_err(r.h, Vec3(d.C * st.xdot + d.G)));
        });
    EXPECT_LT(worst, 1e-13);
  }
}

TEST_P(MachineDynamics, ForwardDynamicsInvertsInverseDynamics) {
  const MachinePtr m = machine();
  for_states(MachineStates(*m, 14), 100, [&](const MachineState& st, MachineStates& rs) {
    const Vec3 xddot = rs.vector(3.0);
    const Vec3 fs = m->simplified_inverse_dynamics(*st.s, st.xdot, xddot);
    EXPECT_LT(rel_err(m->simplified_forward_dynamics(*st.s, st.xdot, fs), xddot), 1e-12);
    const Vec3 fp = m->prototype_inverse_dynamics(*st.s, st.xdot, xddot);
    EXPECT_LT(rel_err(m->prototype_forward_dynamics(*st.s, st.xdot, fp), xddot), 1e-12);
    // And the other way round, from random joint forces.
    const Vec3 f = fp + rs.vector(20.0);
    const Vec3 a_s = m->simplified_forward_dynamics(*st.s, st.xdot, f);
    EXPECT_LT(rel_err(m->simplified_inverse_dynamics(*st.s, st.xdot, a_s), f), 1e-12);
    const Vec3 a_p = m->prototype_forward_dynamics(*st.s, st.xdot, f);
    EXPECT_LT(rel_err(m->prototype_inverse_dynamics(*st.s, st.xdot, a_p), f), 1e-12);
  });
}

// The energies are computed body by body (velocities and heights), not from M: T must be the
// quadratic form of the prototype's M.
TEST_P(MachineDynamics, KineticEnergyIsTheQuadraticFormOfM) {
  const MachinePtr m = machine();
  for_states(MachineStates(*m, 15), 100, [&](const MachineState& st) {
    const RigidBodyDynamics r = prototype(*m, *st.s, st.xdot);
    const double T = m->kinetic_energy(*st.s, st.xdot);
    EXPECT_NEAR(T, 0.5 * st.xdot.dot(r.M * st.xdot), 1e-12 * T);
    EXPECT_EQ(m->kinetic_energy(*st.s, Vec3::Zero()), 0.0);
  });
}

// Lagrange's equations by finite differences of T and V, a second formulation of the
// prototype's h: with T = x_dot^T M x_dot / 2,
//   h(x, x_dot) = M_dot x_dot - d/dx (x_dot^T M x_dot / 2) + grad V.
TEST_P(MachineDynamics, PrototypeSatisfiesLagrangesEquations) {
  const MachinePtr m = machine();
  const auto s2 = m->create_state();
  const double worst = worst_over_states(MachineStates(*m, 16), 60, [&](const MachineState& st) {
    const RigidBodyDynamics d = prototype(*m, *st.s, st.xdot);
    const Mat3 Mdot = rate_along<Mat3>(
        *m, st, [&](const KinematicState& at) { return prototype(*m, at, st.xdot).M; }, 1e-6);
    const Vec3 dTdx = testing::gradient(
        [&](const Vec3& x) {
          m->kinematics(x, *s2);
          return m->kinetic_energy(*s2, st.xdot);
        },
        st.p, 1e-6);
    const Vec3 gradV = testing::gradient(
        [&](const Vec3& x) {
          m->kinematics(x, *s2);
          return m->potential_energy(*s2);
        },
        st.p, 1e-6);
    return rel_err(Vec3(Mdot * st.xdot - dTdx + gradV), d.h);
  });
  EXPECT_LT(worst, 1e-7) << "h against Lagrange by finite differences";
}

// At rest, the forces holding the machine are J^-T of its weights: h(x, 0) is the gradient of
// the potential energy (central differences of V, computed from the bodies' heights), at home
// and along the trajectory; and for the lumped prototype at rest h = G_x, the simplified model's.
TEST_P(MachineDynamics, StaticForcesAreJInverseTransposeOfTheWeights) {
  const MachinePtr m = machine();
  const MachinePtr lumped = m->with_lumped_prototype();
  const auto s2 = m->create_state();
  auto grad_V = [&](const Machine& mm, const Vec3& p) {
    return testing::gradient(
        [&](const Vec3& x) {
          mm.kinematics(x, *s2);
          return mm.potential_energy(*s2);
        },
        p, 1e-6);
  };
  MachineStates rs(*m, 17);
  for (int k = 0; k < 30; ++k) {
    const Vec3 p = k == 0 ? Vec3(m->home()) : rs.position();
    const auto s = testing::state_of(*m, p);
    const Vec3 weights = grad_V(*m, p);
    ASSERT_GT(weights.norm(), 0.0);
    const Vec3 f = m->prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero());
    EXPECT_LT(rel_err(f, joint_forces(*s, weights)), 1e-7) << "p = " << p.transpose();
    EXPECT_LT(rel_err(prototype(*m, *s, Vec3::Zero()).h, weights), 1e-7);
    const TaskSpaceDynamics d = simplified(*lumped, *s, Vec3::Zero());
    EXPECT_LT(rel_err(prototype(*lumped, *s, Vec3::Zero()).h, d.G), 1e-13);
    EXPECT_LT(rel_err(d.G, grad_V(*lumped, p)), 1e-7);
    EXPECT_LT(rel_err(lumped->simplified_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero()),
                      joint_forces(*s, d.G)),
              1e-15);
  }
}

// gravity(): a payload dm on the platform adds its weight -dm gravity() to the task-space load
// of both models and dm I to their mass matrices, so the static forces at home grow by
// J^-T (-dm gravity()); and gravity() is the machine's gravity parameter: doubling it doubles
// the static forces, zero removes them.
TEST_P(MachineDynamics, GravityIsThePlatformWeightsDirection) {
  const MachinePtr m = machine();
  const Vec3 g = m->gravity();
  ASSERT_GT(g.norm(), 0.0);
  const double dm = 0.7;
  const MachinePtr loaded = m->with_payload(dm);
  const auto s = testing::state_of(*m, m->home());
  const Vec3 f0 = m->prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero());
  const Vec3 f1 = loaded->prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero());
  const Vec3 df_expected = joint_forces(*s, Vec3(-dm * g));
  EXPECT_LT(rel_err(Vec3(f1 - f0), df_expected), 1e-12);
  for_states(MachineStates(*m, 18), 20, [&](const MachineState& st) {
    const RigidBodyDynamics r0 = prototype(*m, *st.s, st.xdot);
    const RigidBodyDynamics r1 = prototype(*loaded, *st.s, st.xdot);
    EXPECT_LT(rel_err(Mat3(r1.M - r0.M), Mat3(dm * Mat3::Identity())), 1e-12);
    EXPECT_LT(rel_err(Vec3(r1.h - r0.h), Vec3(-dm * g)), 1e-12);
    const TaskSpaceDynamics d0 = simplified(*m, *st.s, st.xdot);
    const TaskSpaceDynamics d1 = simplified(*loaded, *st.s, st.xdot);
    EXPECT_LT(rel_err(Mat3(d1.M - d0.M), Mat3(dm * Mat3::Identity())), 1e-12);
    EXPECT_LT(rel_err(Vec3(d1.G - d0.G), Vec3(-dm * g)), 1e-12);
    EXPECT_LT((d1.C - d0.C).norm(), 1e-12 * d0.C.norm() + 1e-15);
  });
  // The gravity parameter (kind Gravity) is |gravity()|.
  const ParameterSet& p = m->parameters();
  int gravity_parameters = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.specs()[i].kind != ParameterKind::Gravity) continue;
    ++gravity_parameters;
    const std::string& name = p.specs()[i].name;
    EXPECT_NEAR(g.norm(), p.at(i), 1e-15 * p.at(i)) << name;
    const MachinePtr twice = m->with_parameter(name, 2 * p.at(i));
    EXPECT_LT(rel_err(twice->gravity(), Vec3(2 * g)), 1e-15);
    EXPECT_LT(
        rel_err(twice->prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero()), Vec3(2 * f0)),
        1e-13);
    const MachinePtr none = m->with_parameter(name, 0.0);
    EXPECT_EQ(none->gravity(), Vec3::Zero());
    EXPECT_LT(none->prototype_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero()).norm(),
              1e-14 * f0.norm());
    EXPECT_LT(simplified(*none, *s, Vec3::Zero()).G.norm(), 1e-14 * f0.norm());
  }
  EXPECT_EQ(gravity_parameters, 1);
}

INSTANTIATE_TEST_SUITE_P(Registered, MachineDynamics, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
