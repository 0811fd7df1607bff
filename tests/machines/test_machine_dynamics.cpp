// The simplified model and the rigid-body prototype of every registered machine against their
// structural properties and second formulations: M_x and M symmetric positive definite, the
// skew-symmetry of d/dt M_x - 2 C_x, the regressor, the lumped prototype equal to the simplified
// model, inverse and forward dynamics inverse to each other, the kinetic energy as the quadratic
// form of M, Lagrange's equations (finite differences of the energies) against the prototype's
// h, and gravity: the static forces are J^-T of the weights (the gradient of the potential
// energy, and -m gravity() for a payload on the platform). In the interface's types and the
// machine's dimensions; the derivatives by the pose on the task space's group (x (+) dx =
// TaskSpace::step, tests/support/numdiff.hpp), so that they are in the twist's coordinates as
// M, h, C_x and G_x are.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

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

TaskSpaceDynamics simplified(const Machine& m, const KinematicState& s, const TaskVector& xdot) {
  TaskSpaceDynamics d;
  m.task_space_dynamics(s, xdot, d);
  return d;
}

RigidBodyDynamics prototype(const Machine& m, const KinematicState& s, const TaskVector& xdot) {
  RigidBodyDynamics d;
  m.prototype_dynamics(s, xdot, d);
  return d;
}

// (M as a fixed 3 x 3 for three coordinates: the 3-DOF machines' arithmetic.)
double min_eigenvalue(const TaskMatrix& M) {
  return with_fixed_3x3(M, [](const auto& A) {
    using T = std::decay_t<decltype(A)>;
    return Eigen::SelfAdjointEigenSolver<T>(A).eigenvalues().minCoeff();
  });
}

TaskVector zero_velocity(const Machine& m) { return TaskVector::Zero(m.nv()); }

// What a payload dm on the platform, a point mass at the pose's point, adds: dm I to the mass
// matrices' translations and its weight -dm g to their loads (zero on the rotations).
TaskMatrix payload_mass(const Machine& m, double dm) {
  TaskMatrix out = TaskMatrix::Zero(m.nv(), m.nv());
  const int nt = m.task_space().has_orientation() ? 3 : m.nv();
  out.topLeftCorner(nt, nt) = dm * TaskMatrix::Identity(nt, nt);
  return out;
}
TaskVector payload_weight(const Machine& m, const Vec3& weight) {
  TaskVector out = TaskVector::Zero(m.nv());
  out.head<3>() = weight;
  return out;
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

// d/dt(M_x) - 2 C_x is skew-symmetric; d/dt(M_x) by central differences along p (+) t x_dot
// (finite-difference error ~1e-9 relative to ||C_x||).
TEST_P(MachineDynamics, MdotMinusTwoCIsSkewSymmetric) {
  const MachinePtr m = machine();
  const double worst = worst_over_states(MachineStates(*m, 11), 100, [&](const MachineState& st) {
    const TaskMatrix Mdot = rate_along<TaskMatrix>(
        *m, st, [&](const KinematicState& at) { return simplified(*m, at, st.xdot).M; }, 1e-6);
    const TaskSpaceDynamics d = simplified(*m, *st.s, st.xdot);
    const TaskMatrix N = Mdot - 2.0 * d.C;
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
    const TaskVector a = rs.task_vector(3.0), v = rs.velocity();
    m->regressor(*st.s, st.xdot, a, v, Y);
    ASSERT_EQ(Y.rows(), m->nv());  // (a failure here fails every state)
    ASSERT_EQ(Y.cols(), theta.size());
    const TaskSpaceDynamics d = simplified(*m, *st.s, st.xdot);
    const TaskVector lhs = Y * theta;
    const TaskVector rhs = mul(d.M, a) + mul(d.C, v) + d.G;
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
    // degrees.) A machine may move a link's mass between its bodies (the hexapod's legs: the
    // cylinder's and the rod's), keeping the moving mass and the platform's.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const ParameterKind kind = p.specs()[i].kind;
      if (kind == ParameterKind::Fraction || kind == ParameterKind::Inertia) continue;
      if (kind == ParameterKind::Mass && p.specs()[i].name != base->platform_mass_parameter())
        continue;
      if (kind == ParameterKind::Geometry && p.specs()[i].name.rfind("prototype.", 0) == 0)
        continue;  // a prototype's centre-of-mass distance (the hexapod's legs' bodies)
      EXPECT_DOUBLE_EQ(p.at(i), q.at(i)) << p.specs()[i].name;
    }
    EXPECT_NEAR(lumped->moving_mass(q, 0.0), base->moving_mass(p, 0.0),
                1e-14 * base->moving_mass(p, 0.0));
    const double worst =
        worst_over_states(MachineStates(*base, 13), 100, [&](const MachineState& st) {
          const TaskSpaceDynamics d = simplified(*base, *st.s, st.xdot);
          const TaskSpaceDynamics dl = simplified(*lumped, *st.s, st.xdot);
          EXPECT_EQ(dl.M, d.M);
          EXPECT_EQ(dl.C, d.C);
          EXPECT_EQ(dl.G, d.G);
          const RigidBodyDynamics r = prototype(*lumped, *st.s, st.xdot);
          return std::max(rel_err(r.M, d.M), rel_err(r.h, TaskVector(mul(d.C, st.xdot) + d.G)));
        });
    EXPECT_LT(worst, 1e-13);
  }
}

TEST_P(MachineDynamics, ForwardDynamicsInvertsInverseDynamics) {
  const MachinePtr m = machine();
  for_states(MachineStates(*m, 14), 100, [&](const MachineState& st, MachineStates& rs) {
    const TaskVector xddot = rs.task_vector(3.0);
    const JointVector fs = m->simplified_inverse_dynamics(*st.s, st.xdot, xddot);
    ASSERT_EQ(fs.size(), m->nq());
    EXPECT_LT(rel_err(m->simplified_forward_dynamics(*st.s, st.xdot, fs), xddot), 1e-12);
    const JointVector fp = m->prototype_inverse_dynamics(*st.s, st.xdot, xddot);
    ASSERT_EQ(fp.size(), m->nq());
    EXPECT_LT(rel_err(m->prototype_forward_dynamics(*st.s, st.xdot, fp), xddot), 1e-12);
    // And the other way round, from random joint forces.
    const JointVector f = fp + rs.joint_vector(20.0);
    const TaskVector a_s = m->simplified_forward_dynamics(*st.s, st.xdot, f);
    EXPECT_LT(rel_err(m->simplified_inverse_dynamics(*st.s, st.xdot, a_s), f), 1e-12);
    const TaskVector a_p = m->prototype_forward_dynamics(*st.s, st.xdot, f);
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
    EXPECT_NEAR(T, 0.5 * st.xdot.dot(mul(r.M, st.xdot)), 1e-12 * T);
    EXPECT_EQ(m->kinetic_energy(*st.s, zero_velocity(*m)), 0.0);
  });
}

// Lagrange's equations by finite differences of T and V, a second formulation of the
// prototype's h: with T = x_dot^T M x_dot / 2, the derivatives by x along the group and M_dot
// along p (+) t x_dot,
//   h(x, x_dot) = M_dot x_dot - d/dx (x_dot^T M x_dot / 2) + grad V (+ the Boltzmann-Hamel term
// of the twist's rotations, (0, pi x omega) with (l, pi) = M x_dot, for R^3 x SO(3):
// testing::hamel_term; none for a vector space).
TEST_P(MachineDynamics, PrototypeSatisfiesLagrangesEquations) {
  const MachinePtr m = machine();
  const TaskSpace& space = m->task_space();
  const auto s2 = m->create_state();
  const double worst = worst_over_states(MachineStates(*m, 16), 60, [&](const MachineState& st) {
    const RigidBodyDynamics d = prototype(*m, *st.s, st.xdot);
    const TaskMatrix Mdot = rate_along<TaskMatrix>(
        *m, st, [&](const KinematicState& at) { return prototype(*m, at, st.xdot).M; }, 1e-6);
    const TaskVector dTdx = testing::group_gradient(
        space,
        [&](const TaskPose& x) {
          m->kinematics(x, *s2);
          return m->kinetic_energy(*s2, st.xdot);
        },
        st.p, 1e-6);
    const TaskVector gradV = testing::group_gradient(
        space,
        [&](const TaskPose& x) {
          m->kinematics(x, *s2);
          return m->potential_energy(*s2);
        },
        st.p, 1e-6);
    TaskVector lagrange = mul(Mdot, st.xdot) - dTdx + gradV;
    if (space.has_orientation()) lagrange += testing::hamel_term(space, mul(d.M, st.xdot), st.xdot);
    return rel_err(lagrange, d.h);
  });
  EXPECT_LT(worst, 1e-7) << "h against Lagrange by finite differences";
}

// At rest, the forces holding the machine are J^-T of its weights: h(x, 0) is the gradient of
// the potential energy (central differences of V, computed from the bodies' heights, along the
// group: the static load in the twist's wrench coordinates), at home and along the trajectory;
// and for the lumped prototype at rest h = G_x, the simplified model's.
TEST_P(MachineDynamics, StaticForcesAreJInverseTransposeOfTheWeights) {
  const MachinePtr m = machine();
  const MachinePtr lumped = m->with_lumped_prototype();
  const auto s2 = m->create_state();
  const TaskVector zero = zero_velocity(*m);
  auto grad_V = [&](const Machine& mm, const TaskPose& p) {
    return testing::group_gradient(
        mm.task_space(),
        [&](const TaskPose& x) {
          mm.kinematics(x, *s2);
          return mm.potential_energy(*s2);
        },
        p, 1e-6);
  };
  MachineStates rs(*m, 17);
  for (int k = 0; k < 30; ++k) {
    const TaskPose p = k == 0 ? m->home() : rs.position();
    const auto s = testing::state_of(*m, p);
    const TaskVector weights = grad_V(*m, p);
    ASSERT_GT(weights.norm(), 0.0);
    const JointVector f = m->prototype_inverse_dynamics(*s, zero, zero);
    EXPECT_LT(rel_err(f, joint_forces(*s, weights)), 1e-7) << m->pose_text(p);
    EXPECT_LT(rel_err(prototype(*m, *s, zero).h, weights), 1e-7);
    const TaskSpaceDynamics d = simplified(*lumped, *s, zero);
    EXPECT_LT(rel_err(prototype(*lumped, *s, zero).h, d.G), 1e-13);
    EXPECT_LT(rel_err(d.G, grad_V(*lumped, p)), 1e-7);
    EXPECT_LT(rel_err(lumped->simplified_inverse_dynamics(*s, zero, zero), joint_forces(*s, d.G)),
              1e-15);
  }
}

// gravity(): a payload dm on the platform (a point mass at the pose's point) adds its weight
// -dm gravity() to the task-space load of both models and dm I to their mass matrices (on the
// translations; nothing on a rotation), so the static forces at home grow by J^-T (-dm gravity());
// and gravity() is the machine's gravity parameter: doubling it doubles the static forces, zero
// removes them.
TEST_P(MachineDynamics, GravityIsThePlatformWeightsDirection) {
  const MachinePtr m = machine();
  const Vec3 g = m->gravity();
  ASSERT_GT(g.norm(), 0.0);
  // (The payload's mass and weight are written for the translations x, y, z as the first three
  // task coordinates: R^3 and R^3 x SO(3).)
  ASSERT_TRUE(m->nv() == 3 || m->task_space().has_orientation())
      << "no payload load written for a task space of " << m->nv() << " coordinates";
  const double dm = 0.7;
  const MachinePtr loaded = m->with_payload(dm);
  const auto s = testing::state_of(*m, m->home());
  const TaskVector zero = zero_velocity(*m);
  const TaskVector dweight = payload_weight(*m, -dm * g);
  const TaskMatrix dmass = payload_mass(*m, dm);
  const JointVector f0 = m->prototype_inverse_dynamics(*s, zero, zero);
  const JointVector f1 = loaded->prototype_inverse_dynamics(*s, zero, zero);
  const JointVector df_expected = joint_forces(*s, dweight);
  EXPECT_LT(rel_err(JointVector(f1 - f0), df_expected), 1e-12);
  for_states(MachineStates(*m, 18), 20, [&](const MachineState& st) {
    const RigidBodyDynamics r0 = prototype(*m, *st.s, st.xdot);
    const RigidBodyDynamics r1 = prototype(*loaded, *st.s, st.xdot);
    EXPECT_LT(rel_err(TaskMatrix(r1.M - r0.M), dmass), 1e-12);
    EXPECT_LT(rel_err(TaskVector(r1.h - r0.h), dweight), 1e-12);
    const TaskSpaceDynamics d0 = simplified(*m, *st.s, st.xdot);
    const TaskSpaceDynamics d1 = simplified(*loaded, *st.s, st.xdot);
    EXPECT_LT(rel_err(TaskMatrix(d1.M - d0.M), dmass), 1e-12);
    EXPECT_LT(rel_err(TaskVector(d1.G - d0.G), dweight), 1e-12);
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
    EXPECT_LT(rel_err(twice->prototype_inverse_dynamics(*s, zero, zero), JointVector(2 * f0)),
              1e-13);
    const MachinePtr none = m->with_parameter(name, 0.0);
    EXPECT_EQ(none->gravity(), Vec3::Zero());
    EXPECT_LT(none->prototype_inverse_dynamics(*s, zero, zero).norm(), 1e-14 * f0.norm());
    EXPECT_LT(simplified(*none, *s, zero).G.norm(), 1e-14 * f0.norm());
  }
  EXPECT_EQ(gravity_parameters, 1);
}

INSTANTIATE_TEST_SUITE_P(Registered, MachineDynamics, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
