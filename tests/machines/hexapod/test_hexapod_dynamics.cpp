// The hexapod's two models against independent computations: the simplified model's regressor,
// symmetry, skew property and statics against closed forms; the prototype's mass matrix against
// its body-by-body kinetic energy, its gravity terms against the gradient of its potential energy
// on the group, its Newton-Euler terms against the base-parameter regressor (a second
// formulation), its point-mass form against the simplified model, and its energy along a free
// motion integrated on the group.
#include <gtest/gtest.h>

#include <cmath>

#include "core/machines/hexapod/base_parameters.hpp"
#include "tests/machines/hexapod/hexapod_support.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using testing::as_hexapod;
using testing::default_hexapod;
using testing::hexapod_points;
using testing::rel;

TEST(HexapodSimplifiedModel, RegressorTimesThetaIsTheModel) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  TaskVector v(6);
  v << 0.1, -0.2, 0.3, 0.5, -0.4, 0.2;
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    TaskSpaceDynamics dyn;
    m->task_space_dynamics(*s, d.v, dyn);
    Regressor Y;
    m->regressor(*s, d.v, d.a, v, Y);
    const Eigen::VectorXd model = dyn.M * d.a + dyn.C * v + dyn.G;
    EXPECT_LT(rel(Eigen::VectorXd(Y * m->theta()), model), 1e-14);
    EXPECT_LT(rel(dyn.M, Eigen::MatrixXd(dyn.M.transpose())), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dyn.M).eigenvalues().minCoeff(), 0.0);
  }
}

// dM_x/dt along H1 (central differences) minus 2 C_x is skew.
TEST(HexapodSimplifiedModel, MassMatrixRateMinusTwiceCIsSkew) {
  const auto m = default_hexapod();
  const auto traj = m->default_trajectory();
  const auto s = m->create_state(), a = m->create_state(), b = m->create_state();
  const double h = 1e-6;
  for (double t : {0.1, 0.7, 1.3}) {
    const TrajectoryPoint d = traj->sample(t);
    m->kinematics(d.p, *s);
    m->kinematics(traj->sample(t - h).p, *a);
    m->kinematics(traj->sample(t + h).p, *b);
    TaskSpaceDynamics ds, da, db;
    m->task_space_dynamics(*s, d.v, ds);
    m->task_space_dynamics(*a, d.v, da);
    m->task_space_dynamics(*b, d.v, db);
    const Eigen::MatrixXd N = (db.M - da.M) / (2.0 * h) - 2.0 * ds.C;
    EXPECT_LT(Eigen::MatrixXd(N + N.transpose()).norm(), 1e-8 * N.norm()) << t;
  }
}

// At rest at home the six legs carry m_bar g equally: f_i = m_bar g L / (6 z_home).
TEST(HexapodSimplifiedModel, StaticForcesAtHomeAreTheClosedForm) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  m->kinematics(m->home(), *s);
  const TaskVector zero = TaskVector::Zero(6);
  const double m_bar = 8.08 + 6.0 * 0.5 * (2.991 + 0.553);
  const JointVector f = m->simplified_inverse_dynamics(*s, zero, zero);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f(i), m_bar * 9.81 * s->q(i) / (6.0 * 0.39), 1e-12) << i;
}

// With a w_i per leg the point masses' wrench at rest is that of their weights summed by hand:
// J^T f = (m g e_z, (sum_i w_i m_l r_i) x g e_z); with every w_i = w it is the model.
TEST(HexapodSimplifiedModel, PerLegFactorsGiveTheWeightsOfTheirPointMasses) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  const TaskVector zero = TaskVector::Zero(6);
  JointVector w(6);
  w << 0.1, 0.3, 0.5, 0.7, 0.9, 0.2;
  const double ml = 2.991 + 0.553, g = 9.81;
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    const auto& hs = hexapod::HexapodMachine::state(*s);
    double mass = 8.08;
    Vec3 mc = Vec3::Zero();
    for (int i = 0; i < 6; ++i) mass += w(i) * ml, mc += w(i) * ml * hs.r[i];
    const Eigen::VectorXd wrench =
        s->J.transpose() * m->per_leg_inverse_dynamics(*s, zero, zero, w);
    EXPECT_LT((wrench.head<3>() - Vec3(0, 0, mass * g)).norm(), 1e-12 * mass * g);
    EXPECT_LT((wrench.tail<3>() - mc.cross(Vec3(0, 0, g))).norm(), 1e-12 * mass * g);
    EXPECT_LT(rel(m->per_leg_inverse_dynamics(*s, d.v, d.a, JointVector::Constant(6, 0.5)),
                  m->simplified_inverse_dynamics(*s, d.v, d.a)),
              1e-13);
  }
}

TEST(HexapodPrototype, MassMatrixIsTheBodiesKineticEnergy) {
  const auto m = default_hexapod();
  const auto s = m->create_state();
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    RigidBodyDynamics rb;
    m->prototype_dynamics(*s, d.v, rb);
    EXPECT_LT(rel(rb.M, Eigen::MatrixXd(rb.M.transpose())), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(rb.M).eigenvalues().minCoeff(), 0.0);
    EXPECT_NEAR(0.5 * d.v.dot(rb.M * d.v), m->kinetic_energy(*s, d.v),
                1e-13 * m->kinetic_energy(*s, d.v));
  }
}

// A payload of mass m and radius of gyration k centred on O is a body whose inertia about O is
// m k^2 I in every frame: the prototype's M grows by diag(m I, m k^2 I) in the twist's
// coordinates (translation about O, rotation in the world frame) and h by its weight, at any
// pose and twist.
TEST(HexapodPrototype, APayloadWithItsInertiaAddsItsSpatialInertia) {
  const auto m = default_hexapod();
  const double kg = 1.7, k = 0.06;
  const auto loaded = m->with_payload(kg, k);
  const auto s = m->create_state();
  const auto sl = loaded->create_state();
  TaskMatrix added = TaskMatrix::Zero(6, 6);
  added.topLeftCorner(3, 3) = kg * Mat3::Identity();
  added.bottomRightCorner(3, 3) = kg * k * k * Mat3::Identity();
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    loaded->kinematics(d.p, *sl);
    RigidBodyDynamics a, b;
    m->prototype_dynamics(*s, d.v, a);
    loaded->prototype_dynamics(*sl, d.v, b);
    EXPECT_LT((b.M - a.M - added).norm(), 1e-13 * a.M.norm());
    TaskVector weight = TaskVector::Zero(6);
    weight(2) = kg * m->parameters()["machine.g"];
    EXPECT_LT((b.h - a.h - weight).norm(), 1e-12 * a.h.norm());
  }
  // A negative radius of gyration describes no body.
  EXPECT_THROW((void)m->with_payload(kg, -0.01), ParameterError);
}

// At rest h is gravity's generalised force: the group gradient of the potential energy.
TEST(HexapodPrototype, GravityTermsAreTheGradientOfThePotentialEnergy) {
  const auto m = default_hexapod();
  const auto s = m->create_state(), t = m->create_state();
  const TaskVector zero = TaskVector::Zero(6);
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    m->kinematics(d.p, *s);
    RigidBodyDynamics rb;
    m->prototype_dynamics(*s, zero, rb);
    const TaskVector grad = testing::group_gradient(
        m->task_space(),
        [&](const TaskPose& x) {
          m->kinematics(x, *t);
          return m->potential_energy(*t);
        },
        d.p, 1e-6);
    EXPECT_LT(rel(grad, rb.h), 1e-8);
  }
}

// Newton-Euler (rigid_body_model) and the base parameters' regressor (base_parameters, derived
// from the legs' energies) are two formulations of one prototype.
TEST(HexapodPrototype, NewtonEulerIsTheBaseParameterRegressor) {
  for (const MachinePtr& m : {default_hexapod(), default_hexapod()->with_lumped_prototype()}) {
    const auto s = m->create_state();
    for (const TrajectoryPoint& d : hexapod_points(*m)) {
      m->kinematics(d.p, *s);
      RigidBodyDynamics rb;
      m->prototype_dynamics(*s, d.v, rb);
      Regressor Y;
      m->prototype_regressor(*s, d.v, d.a, Y);
      EXPECT_LT(
          rel(Eigen::VectorXd(Y * m->prototype_base_theta()), Eigen::VectorXd(rb.M * d.a + rb.h)),
          1e-13);
    }
  }
}

// Legs as two point masses (w m_l at P_i, the rest at B_i): the prototype is the simplified model.
TEST(HexapodPrototype, PointMassLegsAreTheSimplifiedModel) {
  const auto m = default_hexapod();
  const MachinePtr lumped = m->with_lumped_prototype();
  const auto s = m->create_state();
  for (const TrajectoryPoint& d : hexapod_points(*m)) {
    lumped->kinematics(d.p, *s);
    RigidBodyDynamics rb;
    lumped->prototype_dynamics(*s, d.v, rb);
    TaskSpaceDynamics dyn;
    m->task_space_dynamics(*s, d.v, dyn);
    EXPECT_LT(rel(rb.M, dyn.M), 1e-14);
    EXPECT_LT(rel(rb.h, Eigen::VectorXd(dyn.C * d.v + dyn.G)), 1e-14);
    EXPECT_LT(rel(lumped->lumped_in_base(m->theta()), lumped->prototype_base_theta()), 1e-15);
  }
}

// Free motion from H1's start under the legs' static forces at home, held: RK4 on the group
// (the pose advanced by the exponential of its twist's step). T + V - f . (L - L0) is constant.
TEST(HexapodPrototype, EnergyIsConservedAlongAFreeMotion) {
  const auto m = default_hexapod();
  const TaskSpace& space = m->task_space();
  const auto s = m->create_state();
  m->kinematics(m->home(), *s);
  const JointVector f = m->prototype_inverse_dynamics(*s, TaskVector::Zero(6), TaskVector::Zero(6));
  const auto traj = m->default_trajectory();
  TaskPose x = traj->sample(0.0).p;
  TaskVector v = 0.2 * traj->sample(0.0).v;
  const auto accel = [&](const TaskPose& xx, const TaskVector& vv) {
    m->kinematics(xx, *s);
    return TaskVector(m->prototype_forward_dynamics(*s, vv, f));
  };
  const auto energy = [&](const TaskPose& xx, const TaskVector& vv) {
    m->kinematics(xx, *s);
    return m->kinetic_energy(*s, vv) + m->potential_energy(*s) - f.dot(s->q);
  };
  const double e0 = energy(x, v), dt = 1e-4;
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {  // 0.2 s
    // RK4 in the twist's coordinates about x: y = (dphi, v), x(t) = x (+) dphi.
    const auto rate = [&](const TaskVector& dx, const TaskVector& vv, TaskVector& ddx,
                          TaskVector& dv) {
      ddx = vv;  // to first order in dx the exponential's rate (the step is O(dt) small)
      dv = accel(space.step(x, dx), vv);
    };
    TaskVector k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    const TaskVector z = TaskVector::Zero(6);
    rate(z, v, k1x, k1v);
    rate(TaskVector(0.5 * dt * k1x), TaskVector(v + 0.5 * dt * k1v), k2x, k2v);
    rate(TaskVector(0.5 * dt * k2x), TaskVector(v + 0.5 * dt * k2v), k3x, k3v);
    rate(TaskVector(dt * k3x), TaskVector(v + dt * k3v), k4x, k4v);
    x = space.step(x, TaskVector(dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)));
    v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    worst = std::max(worst, std::abs(energy(x, v) - e0));
  }
  const double scale = m->kinetic_energy(*s, v) + 1.0;
  RecordProperty("energy_drift_J", testing::sci(worst));
  EXPECT_LT(worst / scale, 1e-10) << "drift " << worst << " J";
}

}  // namespace
}  // namespace pkmlab
