// The 3-PRC's kinematics (docs/MODEL.md section 2) against closed forms and finite differences
// of the inverse kinematics, over its whole workspace. (The generic properties every machine
// has run in tests/machines/.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/machines/prc3/kinematics.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/trajectory.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::prc3 {
namespace {

using testing::central_diff;
using testing::central_diff2;
using testing::RandomStates;
using testing::rel_err;
using testing::worst_over_random_states;

TEST(Geometry, HomeHeightAndSlidersAtHome) {
  const Geometry g = testing::paper_geometry();
  // h0 = sqrt(l^2 - (a - b)^2) = sqrt(0.16 - 0.184^2): the paper prints 0.3552 m.
  EXPECT_NEAR(g.h0(), std::sqrt(0.16 - 0.184 * 0.184), 1e-15);
  EXPECT_NEAR(g.h0(), 0.3552, 5e-5);
  const Vec3 q = inverse_kinematics(g, g.home());
  EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-15);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g.d0(i).norm(), 1.0, 1e-15);
    EXPECT_NEAR(g.d0(i).dot(g.s0(i)), 0.0, 1e-15);
    EXPECT_NEAR(g.r(i).dot(g.s0(i)), 0.0, 1e-15);
    EXPECT_LT(g.d0(i).y(), 0.0);  // rails point outward and down
  }
}

TEST(Geometry, RejectsWhatIsNotAMachine) {
  MachineParams p;
  p.l = 0.1;  // |a - b| = 0.184: the leg cannot reach the platform
  try {
    (void)Geometry::make(p);
    FAIL() << "accepted a leg too short";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "machine.l");
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos);
  }
  p = MachineParams{};
  p.masses.m_s = -1.0;
  EXPECT_THROW((void)Geometry::make(p), ParameterError);
  p = MachineParams{};
  p.alpha = 0.0;
  EXPECT_THROW((void)Geometry::make(p), ParameterError);
}

TEST(Kinematics, IkClosesEveryLoop) {
  const Geometry g = testing::paper_geometry();
  testing::for_random_states(g, 1, 200, [&](const State& s, RandomStates&) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((s.B[i] - s.C[i]).norm(), g.l(), 1e-14);
      EXPECT_NEAR(s.l0[i].dot(g.s0(i)), 0.0, 1e-14);  // the leg stays normal to s_i0
      EXPECT_LT(s.lambda(i), 0.0);                    // the + branch of IK
    }
  });
}

// IK then FK returns the point over a grid covering the reachable workspace around home. The
// grid runs past the workspace boundary (IK radicand < 0) and into its ill-conditioned rim, where
// several forward solutions lie close together; there FK must converge to *a* solution of the
// same joint values, or say why.
TEST(Kinematics, IkThenFkReturnsThePointOverTheWorkspace) {
  const Geometry g = testing::paper_geometry();
  int inside = 0, rim = 0, unreachable = 0, cold_refused = 0;
  for (int ix = -6; ix <= 6; ++ix)
    for (int iy = -8; iy <= 20; ++iy)
      for (int iz = -6; iz <= 6; ++iz) {
        const Vec3 p = g.home() + Vec3(0.015 * ix, 0.01 * iy, 0.015 * iz);
        State s;
        try {
          compute_kinematics(g, p, s, SingularityLimits{0.0, 0.0});
        } catch (const KinematicsError& e) {
          ++unreachable;
          EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable);
          continue;
        }
        // Well inside: every leg at least 0.3 away from its actuator singularity and J_x far
        // from degenerate (|det J_x| at home is 0.43).
        const bool well_inside =
            s.lambda.cwiseAbs().minCoeff() >= 0.3 && std::abs(s.Jx.determinant()) >= 0.1;
        FkResult warm, cold;
        bool cold_ok = true;
        try {
          warm = forward_kinematics(g, s.q, p + Vec3(0.002, -0.001, 0.0015));
        } catch (const KinematicsError& e) {
          ADD_FAILURE() << "warm-start FK failed at p = " << p.transpose() << ": " << e.what();
          continue;
        }
        try {
          cold = forward_kinematics(g, s.q, g.home());
        } catch (const KinematicsError& e) {
          cold_ok = false;
          ++cold_refused;
          EXPECT_NE(std::string(e.what()).find("q = ["), std::string::npos);  // says where
          EXPECT_FALSE(well_inside) << e.what();
        }
        if (well_inside) {
          ++inside;
          EXPECT_LE((warm.p - p).norm(), 1e-12) << "p = " << p.transpose();
          EXPECT_LE(warm.iterations, 8);
          if (cold_ok) {
            EXPECT_LE((cold.p - p).norm(), 1e-12) << "p = " << p.transpose();
          }
        } else {
          ++rim;
          for (const FkResult* r : {&warm, cold_ok ? &cold : nullptr}) {
            if (r == nullptr) continue;
            EXPECT_LE((inverse_kinematics(g, r->p) - s.q).norm(), 1e-12);  // a true solution
          }
        }
      }
  EXPECT_GT(inside, 1500);
  EXPECT_GT(rim, 0);
  EXPECT_GT(unreachable, 0);
  RecordProperty("fk_grid", std::to_string(inside) + " inside, " + std::to_string(rim) + " rim, " +
                                std::to_string(unreachable) + " unreachable, " +
                                std::to_string(cold_refused) + " cold starts refused");
}

TEST(Kinematics, UnreachablePointIsAnErrorNotNaN) {
  const Geometry g = testing::paper_geometry();
  try {
    (void)inverse_kinematics(g, g.home() + Vec3(0.0, 0.2, 0.2));
    FAIL() << "an unreachable point returned";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::Unreachable);
    EXPECT_NE(std::string(e.what()).find("unreachable"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("0.555"), std::string::npos);  // says where
  }
}

TEST(Kinematics, FkNonConvergenceIsReported) {
  const Geometry g = testing::paper_geometry();
  const Vec3 q = inverse_kinematics(g, g.home() + Vec3(0.03, -0.02, 0.01));
  FkOptions opt;
  opt.max_iter = 1;
  try {
    (void)forward_kinematics(g, q, g.home() + Vec3(0.1, 0.1, 0.1), opt);
    FAIL() << "FK converged in one iteration from far away";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(e.kind(), KinematicsError::Kind::NotConverged);
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos);
  }
}

TEST(Kinematics, SingularityMeasuresAtHomeMatchClosedForm) {
  const Geometry g = testing::paper_geometry();
  State s;
  compute_kinematics(g, g.home(), s);
  const double alpha = g.params().alpha;
  // At home l_i0 = ((b - a) r_i + h0 y) / l, so l_i0^T d_i0 = ((b - a) cos a - h0 sin a) / l.
  const double lam = ((0.152 - 0.336) * std::cos(alpha) - g.h0() * std::sin(alpha)) / 0.4;
  const SingularityMeasures m = singularity_measures(s);
  EXPECT_NEAR(m.min_abs_lambda, std::abs(lam), 1e-14);
  EXPECT_GT(m.cond_j, 1.0);
  // Along Eq. 21 the actuator singularity measure stays above 0.8 (MODEL.md section 2).
  const HelixTrajectory traj(g.h0());
  for (double t = 0; t <= 2.0; t += 0.01) {
    compute_kinematics(g, traj.sample(t).p, s);
    EXPECT_GT(singularity_measures(s).min_abs_lambda, 0.8);
  }
}

TEST(Kinematics, SingularityIsReported) {
  const Geometry g = testing::paper_geometry();
  // Raising the platform turns every leg towards the normal of its rail: l_i0^T d_i0 -> 0 at the
  // workspace boundary (the IK radicand is (l lambda)^2). With a limit of 0.3 the singularity is
  // reported before the point becomes unreachable (lambda = -0.235 at dy = 0.2 m).
  State s;
  bool reported = false;
  double last_lambda = 1;
  for (double dy = 0.0; dy < 0.3 && !reported; dy += 0.001) {
    try {
      compute_kinematics(g, g.home() + Vec3(0.0, dy, 0.0), s, SingularityLimits{0.3, 0.0});
      last_lambda = s.lambda.cwiseAbs().minCoeff();
    } catch (const KinematicsError& e) {
      reported = true;
      EXPECT_EQ(e.kind(), KinematicsError::Kind::Singular) << e.what();
      EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos);
    }
  }
  EXPECT_TRUE(reported);
  EXPECT_GT(last_lambda, 0.3);
}

// J, J_dot x_dot and J_dot against central finite differences of IK.
TEST(Kinematics, JacobianMatchesFiniteDifferencesOfIk) {
  const Geometry g = testing::paper_geometry();
  const double worst = worst_over_random_states(g, 2, 100, [&](const State& s, RandomStates&) {
    const Mat3 J_fd =
        testing::jacobian([&](const Vec3& x) { return inverse_kinematics(g, x); }, s.p, 1e-6);
    EXPECT_LT(rel_err(s.J * s.J_inv, Mat3::Identity()), 1e-13);
    return rel_err(J_fd, s.J);
  });
  // Central differences with h = 1e-6 m: truncation ~h^2 |q'''| ~ 1e-11, round-off ~1e-10.
  EXPECT_LT(worst, 1e-8) << "largest relative error of J";
  RecordProperty("jacobian_fd_rel_err", testing::sci(worst));
}

TEST(Kinematics, JdotXdotMatchesSecondDifferenceOfIk) {
  const Geometry g = testing::paper_geometry();
  const double worst = worst_over_random_states(g, 3, 100, [&](const State& s, RandomStates& rs) {
    const Vec3 xdot = rs.vector(0.3);
    // Along p(t) = p + t x_dot (x_ddot = 0): q_ddot = J_dot x_dot.
    const Vec3 fd =
        central_diff2<Vec3>([&](double t) { return inverse_kinematics(g, s.p + t * xdot); }, 1e-3);
    return rel_err(fd, jdot_times_xdot(g, s, xdot));
  });
  // Second difference, h = 1e-3 s: truncation ~h^2 |q''''|/12, round-off ~eps |q| / h^2 ~ 1e-10.
  EXPECT_LT(worst, 1e-5) << "largest relative error of J_dot x_dot";
}

TEST(Kinematics, FullJdotMatchesFiniteDifferenceOfJ) {
  const Geometry g = testing::paper_geometry();
  const double worst = worst_over_random_states(g, 4, 100, [&](const State& s, RandomStates& rs) {
    const Vec3 xdot = rs.vector(0.3);
    const Mat3 fd = central_diff<Mat3>(
        [&](double t) { return Mat3(testing::state_at(g, s.p + t * xdot).J); }, 1e-6);
    const Mat3 exact = jdot(g, s, xdot);
    EXPECT_LT(rel_err(exact * xdot, jdot_times_xdot(g, s, xdot)), 1e-12);
    return rel_err(fd, exact);
  });
  EXPECT_LT(worst, 1e-7) << "largest relative error of J_dot";
}

// J = J_q^-1 J_x (Eq. 4): row i is the unit leg vector l_i0 over lambda_i = l_i0^T d_i0, so the
// actuator singularity measure min |lambda_i| is min_i 1 / ||J_i||, and det J = det J_x / prod
// lambda_i.
TEST(Kinematics, JacobianRowsAreTheLegsOverLambda) {
  const Geometry g = testing::paper_geometry();
  testing::for_random_states(g, 5, 100, [&](const State& s, RandomStates&) {
    double min_inv_row = INFINITY;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.l0[i].norm(), 1.0, 1e-14);
      EXPECT_NEAR(s.lambda(i), s.l0[i].dot(g.d0(i)), 1e-15);
      EXPECT_LT(testing::rel_err(Eigen::RowVector3d(s.J.row(i)),
                                 Eigen::RowVector3d(s.l0[i].transpose() / s.lambda(i))),
                1e-14);
      min_inv_row = std::min(min_inv_row, 1.0 / s.J.row(i).norm());
    }
    const SingularityMeasures m = singularity_measures(s);
    EXPECT_NEAR(m.min_abs_lambda, min_inv_row, 1e-14);
    EXPECT_NEAR(m.det_jx, s.Jx.determinant(), 1e-15);
    EXPECT_NEAR(s.J.determinant(), m.det_jx / s.lambda.prod(), 1e-12 * std::abs(s.J.determinant()));
  });
}

// The passive-joint rates against central differences of the joints' positions along
// p + t x_dot: the R joint's angle (the leg's rotation about s_i0 from its direction at home),
// the C joint's rotation (the same angle: the platform does not rotate), and the C joint's slide
// (the leg's lower end B_i along s_i0 from the platform point p + b r_i).
TEST(Kinematics, PassiveJacobianMatchesFiniteDifferencesOfTheJointPositions) {
  const auto m = testing::paper_machine();
  const Geometry& g = m->geometry();
  State home;
  compute_kinematics(g, g.home(), home);
  auto positions = [&](const Vec3& p) {
    State s;
    compute_kinematics(g, p, s);
    Eigen::Matrix<double, 9, 1> out;
    for (int i = 0; i < 3; ++i) {
      const Vec3& s0 = g.s0(i);
      const double angle = std::atan2(s0.dot(home.l0[i].cross(s.l0[i])), home.l0[i].dot(s.l0[i]));
      out(i) = angle;
      out(3 + i) = angle;
      out(6 + i) = s0.dot(s.B[i] - (p + g.b() * g.r(i)));
    }
    return out;
  };
  ASSERT_EQ(m->passive_rates().size(), 9u);
  double worst = 0;
  testing::for_random_states(g, 6, 100, [&](const State& s, RandomStates& rs) {
    const Vec3 xdot = rs.vector(0.3);
    PassiveJacobian Jp;
    m->passive_jacobian(s, Jp);
    ASSERT_EQ(Jp.rows(), 9);  // (a failure here fails every state)
    const Eigen::Matrix<double, 9, 1> fd =
        (positions(s.p + 1e-6 * xdot) - positions(s.p - 1e-6 * xdot)) / 2e-6;
    const Eigen::Matrix<double, 9, 1> exact = Jp * xdot;
    worst = std::max(worst, (fd - exact).norm() / exact.norm());
  });
  EXPECT_LT(worst, 1e-8) << "largest relative error of the passive rates";
}

TEST(Trajectory, SliderRangeAlongEq21) {
  const Geometry g = testing::paper_geometry();
  const HelixTrajectory traj(g.h0());
  double lo = 1, hi = -1;
  for (int k = 0; k <= 2000; ++k) {
    const Vec3 q = inverse_kinematics(g, traj.sample(k * 1e-3).p);
    lo = std::min(lo, q.minCoeff());
    hi = std::max(hi, q.maxCoeff());
  }
  // MODEL.md section 2: the sliders stay within d in [-0.014, 0.065] m.
  EXPECT_GT(lo, -0.0145);
  EXPECT_LT(hi, 0.0655);
  EXPECT_LT(lo, -0.013);
  EXPECT_GT(hi, 0.064);
}

}  // namespace
}  // namespace pkmlab::prc3
