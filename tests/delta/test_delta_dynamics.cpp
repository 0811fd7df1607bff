// The Delta's dynamics (docs/MODEL.md sections 6.3-6.4): the lumped prototype against the
// simplified model, the static torques at home against a hand derivation, the regressor and the
// identifiability of theta, the per-arm model, Lagrange's equations (finite differences of the
// body-by-body energies) and energy conservation on CVODE.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "solvers/cvode_integrator.hpp"
#include "tests/delta/delta_support.hpp"

namespace pkmlab::delta {
namespace {

using testing::rel_err;

std::shared_ptr<const DeltaMachine> with_w(double w) {
  return testing::delta_with("model.mass_factor_w", w);
}

// Bars of two point masses at w (with_lumped_prototype) are the simplified model to round-off.
TEST(DeltaDynamics, LumpedPrototypeEqualsTheSimplifiedModel) {
  testing::RandomStates rs(10);
  double worst = 0;
  for (double w : {0.0, 0.25, 0.5, 0.7, 1.0}) {
    const auto m = with_w(w);
    const MachinePtr lumped = m->with_lumped_prototype();
    const auto s = m->create_state();
    for (int k = 0; k < 40; ++k) {
      const Vec3 xdot = rs.vector(1.5);
      m->kinematics(rs.position(), *s, SingularityLimits{});
      RigidBodyDynamics r;
      lumped->prototype_dynamics(*s, xdot, r);
      TaskSpaceDynamics d;
      m->task_space_dynamics(*s, xdot, d);
      worst = std::max(worst, rel_err(r.M, d.M));
      worst = std::max(worst, rel_err(r.h, Vec3(d.C * xdot + d.G)));
    }
  }
  EXPECT_LT(worst, 1e-13);
  RecordProperty("lumped_vs_model_rel_err", testing::sci(worst));
}

// The holding torque at p = (0, 0, -1) by hand (docs/MODEL.md section 6.4), nothing of the
// machine's code but its parameter values. By symmetry every arm carries the same torque tau.
//  - q: the root of x cos q - z sin q = K with the larger cos q, found here by bisection on
//    [0, pi/2] (x = r3 - r0, z = -1, K = (x^2 + z^2 + l1^2 - l2^2) / (2 l1)).
//  - A bar with ball joints at rest carries its weight m g at G = B + c (C - B) as
//    (1 - c) m g at B and c m g at C, plus an axial force F along u = (C - B) / l2 (moments
//    about B). The platform: m_platform g + 3 c m_pair g down, balanced by the three axial
//    forces: 3 F u_z = -(m_platform + 3 c m_pair) g (the radial parts cancel), F = pair's force.
//  - The upper arm, moments about its motor axis a = e_z x e: with r = cos q e - sin q e_z and
//    t = -sin q e - cos q e_z (a x r = t), a weight W at distance d along r has the moment
//    (d r x (-W e_z)) . a = W d cos q, and the force F u at B the moment l1 F (r x u) . a =
//    -l1 F (u . t) = -l1 F lambda. Balance: tau + g cos q (m_arm d1 + (m_elbow + (1 - c)
//    m_pair) l1) - l1 F lambda = 0, so
//      tau = -g cos q (m_arm d1 + (m_elbow + (1 - c) m_pair) l1)
//            + (m_platform + 3 c m_pair) g l1 lambda / (3 u_z).
double hand_static_torque(const ParameterSet& p, double c) {
  const double r0 = p["machine.r0"], r3 = p["machine.r3"], l1 = p["machine.l1"],
               l2 = p["machine.l2"], g = p["machine.g"];
  const double x = r3 - r0, z = -1.0, K = (x * x + z * z + l1 * l1 - l2 * l2) / (2 * l1);
  double lo = 0.0, hi = kPi / 2;  // x cos q - z sin q - K changes sign once here
  auto f = [&](double q) { return x * std::cos(q) - z * std::sin(q) - K; };
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0) == (f(lo) > 0) ? lo : hi) = mid;
  }
  const double q = 0.5 * (lo + hi);
  // In the plane of arm 1 (e = x axis): B = (r0 + l1 cos q, -l1 sin q), C = (r3, -1).
  const double ur = (r3 - r0 - l1 * std::cos(q)) / l2, uz = (-1.0 + l1 * std::sin(q)) / l2;
  const double lambda = -std::sin(q) * ur - std::cos(q) * uz;
  const double m_pair = 2 * p["masses.m_bar"];
  const double arm_moment =
      p["masses.m_arm"] * p["arm.com_distance"] + (p["masses.m_elbow"] + (1 - c) * m_pair) * l1;
  return -g * std::cos(q) * arm_moment +
         (p["masses.m_platform"] + 3 * c * m_pair) * g * l1 * lambda / (3 * uz);
}

TEST(DeltaDynamics, StaticTorquesAtHomeEqualTheHandDerivation) {
  const auto m = testing::default_delta();
  const auto s = m->create_state();
  m->kinematics(Vec3(0.0, 0.0, -1.0), *s, SingularityLimits{});
  const Vec3 zero = Vec3::Zero();
  const double tau_half = hand_static_torque(m->parameters(), 0.5);
  const Vec3 proto = m->prototype_inverse_dynamics(*s, zero, zero);
  const Vec3 model = with_w(0.5)->simplified_inverse_dynamics(*s, zero, zero);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(proto(i), tau_half, 1e-12 * std::abs(tau_half)) << "prototype, arm " << i + 1;
    EXPECT_NEAR(model(i), tau_half, 1e-12 * std::abs(tau_half)) << "model, arm " << i + 1;
  }
  // Another split: the prototype at c and the model at w = c hold the machine alike.
  const double tau_03 = hand_static_torque(m->parameters(), 0.3);
  const Vec3 proto03 = testing::delta_with("prototype.forearm_com_fraction", 0.3)
                           ->prototype_inverse_dynamics(*s, zero, zero);
  const Vec3 model03 = with_w(0.3)->per_leg_inverse_dynamics(*s, zero, zero, Vec3::Constant(0.3));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(proto03(i), tau_03, 1e-12 * std::abs(tau_03));
    EXPECT_NEAR(model03(i), tau_03, 1e-12 * std::abs(tau_03));
  }
  EXPECT_LT(tau_half, 0.0);  // the motors hold the arms up (q positive down)
  RecordProperty("static_torque_home_Nm", testing::sci(tau_half));
  RecordProperty("q_home_deg", testing::sci(s->q(0) * 180 / kPi));
}

TEST(DeltaDynamics, RegressorTimesThetaIsTheModel) {
  testing::RandomStates rs(11);
  for (double w : {0.0, 0.5, 0.8}) {
    const auto m = with_w(w);
    const ParamVector theta = m->theta();
    ASSERT_EQ(theta.size(), 3);
    ASSERT_EQ(m->theta_names().size(), 3u);
    const auto s = m->create_state();
    Regressor Y;
    for (int k = 0; k < 50; ++k) {
      const Vec3 xdot = rs.vector(1.5), a = rs.vector(5.0), v = rs.vector(1.5);
      m->kinematics(rs.position(), *s, SingularityLimits{});
      m->regressor(*s, xdot, a, v, Y);
      ASSERT_EQ(Y.cols(), 3);
      TaskSpaceDynamics d;
      m->task_space_dynamics(*s, xdot, d);
      EXPECT_LT(rel_err(Vec3(Y * theta), Vec3(d.M * a + d.C * v + d.G)), 1e-13);
    }
  }
}

// theta is identifiable (the regressor stacked over states has rank 3), and it is all the model
// knows of the masses: masses moved so that theta stays (platform -3 w dm, elbow -(1 - w) dm,
// bars +dm) leave M_x, C_x and G_x unchanged, while the prototype sees the change.
TEST(DeltaDynamics, ThetaIsIdentifiableAndSufficient) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(12);
  const auto s = m->create_state();
  Eigen::MatrixXd stacked(3 * 60, 3);
  Regressor Y;
  for (int k = 0; k < 60; ++k) {
    m->kinematics(rs.position(), *s, SingularityLimits{});
    m->regressor(*s, rs.vector(1.5), rs.vector(5.0), rs.vector(1.5), Y);
    stacked.block(3 * k, 0, 3, 3) = Y;
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(stacked).singularValues();
  EXPECT_GT(sv(2) / sv(0), 1e-4) << "singular values " << sv.transpose();

  const double w = 0.5, dm_bar = 0.05;
  ParameterSet p = m->parameters();
  p.set("masses.m_bar", p["masses.m_bar"] + dm_bar);
  p.set("masses.m_platform", p["masses.m_platform"] - 3 * w * 2 * dm_bar);
  p.set("masses.m_elbow", p["masses.m_elbow"] - (1 - w) * 2 * dm_bar);
  const auto other = testing::machine(p);
  EXPECT_LT(rel_err(Vec3(other->theta()), Vec3(m->theta())), 1e-15);
  for (int k = 0; k < 20; ++k) {
    const Vec3 xdot = rs.vector(1.5);
    m->kinematics(rs.position(), *s, SingularityLimits{});
    TaskSpaceDynamics a, b;
    m->task_space_dynamics(*s, xdot, a);
    other->task_space_dynamics(*s, xdot, b);
    EXPECT_LT(rel_err(b.M, a.M), 1e-14);
    EXPECT_LT(rel_err(b.C, a.C), 1e-14);
    EXPECT_LT(rel_err(b.G, a.G), 1e-14);
    RigidBodyDynamics ra, rb;
    m->prototype_dynamics(*s, xdot, ra);
    other->prototype_dynamics(*s, xdot, rb);
    EXPECT_GT(rel_err(rb.M, ra.M), 1e-4);
  }
}

// One w per arm: equal w_i give the model; each arm's w acts on its own arm's lumped masses, so
// the torque is affine in each w_i (the second difference in w_1 vanishes).
TEST(DeltaDynamics, PerArmModelWithEqualFactorsIsTheModel) {
  testing::RandomStates rs(13);
  const auto m = with_w(0.4);
  const auto s = m->create_state();
  for (int k = 0; k < 30; ++k) {
    const Vec3 xdot = rs.vector(1.5), xddot = rs.vector(5.0);
    m->kinematics(rs.position(), *s, SingularityLimits{});
    const Vec3 f = m->simplified_inverse_dynamics(*s, xdot, xddot);
    EXPECT_LT(rel_err(m->per_leg_inverse_dynamics(*s, xdot, xddot, Vec3::Constant(0.4)), f), 1e-13);
    auto at = [&](double w1) {
      return m->per_leg_inverse_dynamics(*s, xdot, xddot, Vec3(w1, 0.4, 0.4));
    };
    EXPECT_LT((at(0.2) - 2 * at(0.5) + at(0.8)).norm(), 1e-12 * f.norm());
    EXPECT_GT((at(0.8) - at(0.2)).norm(), 1e-6 * f.norm());
  }
  EXPECT_THROW(
      (void)m->per_leg_inverse_dynamics(*s, Vec3::Zero(), Vec3::Zero(), Vec3(0.5, 1.2, 0.5)),
      ParameterError);
}

// Lagrange's equations by finite differences of the body-by-body energies:
//   h = M_dot x_dot - d/dx (x_dot^T M x_dot / 2) + grad V,  and T = x_dot^T M x_dot / 2.
TEST(DeltaDynamics, PrototypeSatisfiesLagrangesEquations) {
  const auto m = testing::default_delta();
  testing::RandomStates rs(14);
  const auto s = m->create_state(), s2 = m->create_state();
  double worst = 0;
  for (int k = 0; k < 40; ++k) {
    const Vec3 p = rs.position(), xdot = rs.vector(1.5);
    m->kinematics(p, *s, SingularityLimits{});
    RigidBodyDynamics d;
    m->prototype_dynamics(*s, xdot, d);
    const double T = m->kinetic_energy(*s, xdot);
    EXPECT_NEAR(T, 0.5 * xdot.dot(d.M * xdot), 1e-12 * T);
    const Mat3 Mdot = testing::central_diff<Mat3>(
        [&](double t) {
          m->kinematics(p + t * xdot, *s2, SingularityLimits{});
          RigidBodyDynamics r;
          m->prototype_dynamics(*s2, xdot, r);
          return Mat3(r.M);
        },
        1e-6);
    Vec3 dTdx, gradV;
    for (int j = 0; j < 3; ++j) {
      auto at = [&](double h, bool kinetic) {
        m->kinematics(p + h * Vec3::Unit(j), *s2, SingularityLimits{});
        return kinetic ? m->kinetic_energy(*s2, xdot) : m->potential_energy(*s2);
      };
      dTdx(j) = (at(1e-6, true) - at(-1e-6, true)) / 2e-6;
      gradV(j) = (at(1e-6, false) - at(-1e-6, false)) / 2e-6;
    }
    worst = std::max(worst, rel_err(Vec3(Mdot * xdot - dTdx + gradV), d.h));
  }
  EXPECT_LT(worst, 1e-7);
}

// Free motion (tau = 0) from the state of D1 at t = 0, 0.3 s on CVODE (Adams, rtol 1e-10):
// T + V drifts by less than 1e-6 of the largest kinetic energy reached.
struct FreeMotion {
  std::shared_ptr<const DeltaMachine> m;
  std::unique_ptr<KinematicState> s;
  static void rhs(void* ctx, double, const double* y, double* ydot) {
    auto& f = *static_cast<FreeMotion*>(ctx);
    const Vec3 x(y[0], y[1], y[2]), xdot(y[3], y[4], y[5]);
    f.m->kinematics(x, *f.s, SingularityLimits{});
    const Vec3 xddot = f.m->prototype_forward_dynamics(*f.s, xdot, Vec3::Zero());
    for (int k = 0; k < 3; ++k) {
      ydot[k] = xdot(k);
      ydot[3 + k] = xddot(k);
    }
  }
};

TEST(DeltaDynamics, EnergyIsConservedWithZeroTorque) {
  FreeMotion fm{testing::default_delta(), nullptr};
  fm.s = fm.m->create_state();
  IntegratorOptions opt;
  opt.method = OdeMethod::Adams;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  CvodeIntegrator cv(6, &FreeMotion::rhs, &fm, opt);
  const TrajectoryPoint d0 = fm.m->default_trajectory()->sample(0.0);
  double y[6] = {d0.p.x(), d0.p.y(), d0.p.z(), d0.v.x(), d0.v.y(), d0.v.z()};
  cv.reset(0.0, y);
  auto energy = [&](double& T) {
    const Vec3 x(y[0], y[1], y[2]), xdot(y[3], y[4], y[5]);
    fm.m->kinematics(x, *fm.s, SingularityLimits{});
    T = fm.m->kinetic_energy(*fm.s, xdot);
    return T + fm.m->potential_energy(*fm.s);
  };
  double T = 0;
  const double E0 = energy(T);
  double T_max = T, drift = 0, z_min = y[2];
  for (int k = 1; k <= 300; ++k) {
    cv.advance(1e-3 * k, y);
    drift = std::max(drift, std::abs(energy(T) - E0));
    T_max = std::max(T_max, T);
    z_min = std::min(z_min, y[2]);
  }
  EXPECT_GT(d0.p.z() - z_min, 0.05);  // it really falls: energy is exchanged
  EXPECT_LT(drift / T_max, 1e-6) << "drift " << drift << " J, T_max " << T_max << " J";
  RecordProperty("relative_energy_drift", testing::sci(drift / T_max));
}

}  // namespace
}  // namespace pkmlab::delta
