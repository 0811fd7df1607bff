// The 3-PRC's simplified model (docs/MODEL.md section 3) against its structural properties and
// closed forms, for several w and both readings of M_l.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/errors.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/machines/prc3/simplified_model.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::prc3 {
namespace {

using testing::rel_err;

SimplifiedModel paper_model(double w = 0.58, MlReading r = MlReading::Consistent) {
  SimplifiedModel m;
  m.mass_factor_w = w;
  m.ml_reading = r;
  return m;
}

// The paper's machine (Table 1, uniform-rod legs) with the simplified model m (its masses are
// Table 1's too): the Machine interface's inverse and forward dynamics of the model.
std::shared_ptr<const Prc3Machine> machine_with(const SimplifiedModel& m) {
  return Prc3Machine::make(MachineParams{}, RigidBodyModel::uniform_rods(Masses{}, 0.4, 9.807), m);
}

TEST(SimplifiedModel, LumpedMassesConserveTheLegAndGiveThePapersBound) {
  const SimplifiedModel m = paper_model();
  // Eqs. 6-7: the legs' mass is split, never created.
  EXPECT_NEAR(m.m_bar_p() + 3 * m.m_bar_s(), 3.982 + 3 * 1.297 + 3 * 0.906, 1e-12);
  // Section 6.2: ||0.2 [m_s, m_p, m_l]|| at w = 0.58 is the paper's 1.17.
  EXPECT_NEAR((0.2 * Vec3(m.m_bar_s(), m.m_bar_p(), 0.906)).norm(), 1.17, 0.006);
}

TEST(SimplifiedModel, RejectsWOutsideUnitInterval) {
  SimplifiedModel m = paper_model(1.5);
  try {
    m.validate();
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "model.mass_factor_w");
  }
  m = paper_model(-0.1);
  EXPECT_THROW(m.validate(), ParameterError);
}

TEST(SimplifiedModel, MassMatrixIsSymmetricPositiveDefinite) {
  const Geometry g = testing::paper_geometry();
  testing::RandomStates rs(10);
  for (double w : {0.0, 0.3, 0.58, 1.0})
    for (MlReading r : {MlReading::Consistent, MlReading::Printed})
      for (int k = 0; k < 50; ++k) {
        State s;
        compute_kinematics(g, rs.position(g), s);
        TaskSpaceDynamics d;
        task_space_dynamics(g, paper_model(w, r), s, rs.vector(0.3), d);
        EXPECT_LT((d.M - d.M.transpose()).norm(), 1e-13 * d.M.norm());
        Eigen::SelfAdjointEigenSolver<TaskMatrix> eig(d.M);
        EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
      }
}

// d/dt(M_x) - 2 C_x is skew-symmetric; d/dt(M_x) by central differences along p + t x_dot.
TEST(SimplifiedModel, MdotMinusTwoCIsSkewSymmetric) {
  const Geometry g = testing::paper_geometry();
  testing::RandomStates rs(11);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    const Vec3 p = rs.position(g), xdot = rs.vector(0.3);
    const SimplifiedModel model = paper_model(0.58);
    auto M_at = [&](double t) {
      State s;
      compute_kinematics(g, p + t * xdot, s);
      TaskSpaceDynamics d;
      task_space_dynamics(g, model, s, xdot, d);
      return Mat3(d.M);
    };
    const Mat3 Mdot = testing::central_diff<Mat3>(M_at, 1e-6);
    State s;
    compute_kinematics(g, p, s);
    TaskSpaceDynamics d;
    task_space_dynamics(g, model, s, xdot, d);
    const Mat3 N = Mdot - 2.0 * d.C;
    worst = std::max(worst, (N + N.transpose()).norm() / d.C.norm());
  }
  // Finite-difference error ~1e-9 relative to ||C_x||.
  EXPECT_LT(worst, 1e-6) << "largest ||N + N^T|| / ||C_x||";
}

TEST(SimplifiedModel, RegressorTimesThetaIsTheModel) {
  const Geometry g = testing::paper_geometry();
  testing::RandomStates rs(12);
  for (MlReading r : {MlReading::Consistent, MlReading::Printed})
    for (int k = 0; k < 100; ++k) {
      const SimplifiedModel model = paper_model(0.1 + 0.008 * k, r);
      State s;
      compute_kinematics(g, rs.position(g), s);
      const Vec3 xdot = rs.vector(0.3), a = rs.vector(3.0), v = rs.vector(0.3);
      TaskSpaceDynamics d;
      task_space_dynamics(g, model, s, xdot, d);
      const Vec3 lhs = regressor(g, model, s, xdot, a, v) * model.theta();
      const Vec3 rhs = d.M * a + d.C * v + d.G;
      EXPECT_LT(rel_err(lhs, rhs), 1e-13);
    }
}

TEST(SimplifiedModel, ReadingsOfMlAgreeAtOneHalfOnly) {
  const Geometry g = testing::paper_geometry();
  State s;
  compute_kinematics(g, g.home() + Vec3(0.02, -0.01, 0.03), s);
  TaskSpaceDynamics a, b;
  task_space_dynamics(g, paper_model(0.5, MlReading::Consistent), s, Vec3(0.1, 0, 0.1), a);
  task_space_dynamics(g, paper_model(0.5, MlReading::Printed), s, Vec3(0.1, 0, 0.1), b);
  EXPECT_LT((a.M - b.M).norm(), 1e-14);
  task_space_dynamics(g, paper_model(0.58, MlReading::Consistent), s, Vec3(0.1, 0, 0.1), a);
  task_space_dynamics(g, paper_model(0.58, MlReading::Printed), s, Vec3(0.1, 0, 0.1), b);
  EXPECT_GT((a.M - b.M).norm(), 1e-3);
}

// Statics at home by hand. At home every l_i0 = ((b - a) r_i + h0 y) / l and, by symmetry, the
// three forces are equal: J^T f = f sum_i l_i0 / lambda_i = f (3 h0 / (l lambda)) y, so
//   f_i = -m_s g sin(alpha) + m_p g l lambda / (3 h0),  lambda = ((b - a) cos a - h0 sin a) / l.
double static_force_at_home(double m_s, double m_p) {
  const double a = 0.336, b = 0.152, l = 0.4, g = 9.807, al = kPi / 6;
  const double h0 = std::sqrt(l * l - (a - b) * (a - b));
  const double lambda = ((b - a) * std::cos(al) - h0 * std::sin(al)) / l;
  return -m_s * g * std::sin(al) + m_p * g * l * lambda / (3 * h0);
}

TEST(SimplifiedModel, StaticForceAtHomeMatchesHandDerivation) {
  const Geometry g = testing::paper_geometry();
  State s;
  compute_kinematics(g, g.home(), s);
  for (double w : {0.0, 0.5, 0.58, 1.0}) {
    const SimplifiedModel m = paper_model(w);
    const Vec3 f = machine_with(m)->simplified_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
    const double expected = static_force_at_home(1.297 + (1 - w) * 0.906, 3.982 + 3 * w * 0.906);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f(i), expected, 1e-12);
  }
  // MODEL.md: -25.46 N at w = 0.58, -25.14 N at w = 1/2 (the paper's Fig. 4 starts near -25 N).
  EXPECT_NEAR(static_force_at_home(1.297 + 0.42 * 0.906, 3.982 + 1.74 * 0.906), -25.46, 0.005);
  EXPECT_NEAR(static_force_at_home(1.297 + 0.5 * 0.906, 3.982 + 1.5 * 0.906), -25.14, 0.005);
}

TEST(SimplifiedModel, ForwardDynamicsInvertsInverseDynamics) {
  testing::expect_forward_inverts_inverse(*machine_with(paper_model()),
                                          &Machine::simplified_inverse_dynamics,
                                          &Machine::simplified_forward_dynamics, 13, 50);
}

}  // namespace
}  // namespace pkmlab::prc3
