// Issue 13, friction: (a) the friction power of the actuated and passive joints is never
// negative, and with LuGre the power less the bristles' energy rate d/dt(sigma_0 |z|^2 / 2) is
// never negative within the bristles' invariant set |z| <= F_s / sigma_0; (b) in the open loop
// under a constant command, T + V - (work of the command) falls by exactly the integral of the
// friction power (energy balance, to the integrator's tolerance), and with LuGre the energy
// dissipated (that integral less the bristles' stored energy) never decreases; (c) LuGre in
// steady sliding (its bristle ODE integrated to equilibrium at constant velocity) gives the
// unsmoothed Stribeck curve b v + sign(v) (F_c + (F_s - F_c) exp(-(v / v_S)^2)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/effects/friction.hpp"
#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

using effects::FrictionLaw;
using effects::PlantEffects;

class Friction : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    m_ = default_machine(GetParam());
    sc_ = testing::scales_of(*m_);
    ASSERT_GT(sc_.force, 0.0);
    ASSERT_GT(sc_.speed, 0.0);
  }
  MachinePtr m_;
  testing::MachineScales sc_;
};

TEST_P(Friction, PowerIsNeverNegativeAtRandomStates) {
  for (bool lugre : {false, true}) {
    SCOPED_TRACE(lugre ? "lugre" : "stribeck");
    const PlantEffects e = testing::friction_everywhere(sc_, lugre);
    auto p = testing::effects_plant(m_, e);
    const effects::EffectsLayout& L = p->layout();
    if (lugre) {
      ASSERT_EQ(L.lugre, 0);
      ASSERT_GT(L.passive_size, 0);
    }
    testing::MachineStates states(*m_, 1313u);
    std::mt19937_64 rng(77u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> z(static_cast<std::size_t>(p->state_size()), 0.0);
    double worst = INFINITY, largest = 0;
    int negative = 0;
    for (int k = 0; k < 400; ++k) {
      testing::MachineState st = states.next();
      if (k % 4 == 1) st.xdot = states.velocity(1e-3);  // near rest: the smoothing's range
      if (lugre) {
        // Each bristle within its invariant set: a component of a group of up to three within
        // F_s / (sigma_0 sqrt 3) keeps the group's |z| <= F_s / sigma_0; some at the bound.
        const auto fill = [&](int at, int n, const FrictionLaw& law, double factor) {
          for (int j = 0; j < n; ++j)
            z[static_cast<std::size_t>(at + j)] =
                (k % 10 == 0 ? (j % 2 ? 1.0 : -1.0) : u(rng)) * factor * law.stiction / law.sigma0;
        };
        fill(L.lugre, m_->nq(), e.actuated, 1.0);
        // The passive block mixes laws; bound each component by the smaller F_s / sigma_0.
        const double zp = std::min(
            e.passive_rotation.stiction / e.passive_rotation.sigma0,
            sc_.slide_speed > 0 ? e.passive_slide.stiction / e.passive_slide.sigma0 : INFINITY);
        for (int j = 0; j < L.passive_size; ++j)
          z[static_cast<std::size_t>(L.passive + j)] =
              (k % 10 == 0 ? 1.0 : u(rng)) * zp / std::sqrt(3.0);
      }
      const effects::FrictionPower P = p->friction_power(*st.s, st.xdot, z.data());
      const double dissipated = P.actuated + P.passive - P.bristle_rate;
      if (!lugre) {
        EXPECT_GE(P.actuated, 0.0);
        EXPECT_GE(P.passive, 0.0);
        EXPECT_EQ(P.bristle_rate, 0.0);
      }
      largest =
          std::max({largest, std::abs(P.actuated), std::abs(P.passive), std::abs(P.bristle_rate)});
      worst = std::min(worst, dissipated);
      if (dissipated < 0.0) ++negative;
    }
    ASSERT_GT(largest, 0.0);
    // Round-off of the terms' cancellation only.
    EXPECT_GE(worst, -1e-12 * largest) << negative << " negative of 400; largest term " << largest;
    RecordProperty(lugre ? "lugre_min_dissipation_W" : "stribeck_min_power_W", testing::sci(worst));
  }
}

// The open loop from home at a velocity under the constant command that holds the platform at
// home: E(t) - E(0) - f . (q(t) - q(0)) = -W(t), W the integral of the friction power (the
// command's power is f . q_dot whatever the task space, so its work is f . (q(t) - q(0))).
// The initial velocity: (0.15, -0.1, 0.1) m/s, and with orientation (0.3, -0.2, 0.25) rad/s.
void energy_balance(const MachinePtr& m, const PlantEffects& e, double duration) {
  auto p = testing::effects_plant(m, e);
  auto s0 = m->create_state();
  m->kinematics(m->home(), *s0);
  const int nq = m->nq();
  const TaskVector zero = TaskVector::Zero(m->nv());
  const JointVector f = m->prototype_inverse_dynamics(*s0, zero, zero);
  TaskVector xdot0 = zero;
  xdot0.head<3>() = Vec3(0.15, -0.1, 0.1);
  if (m->task_space().has_orientation())
    xdot0.segment<3>(m->task_space().rotations_from()) = Vec3(0.3, -0.2, 0.25);
  testing::OpenLoop L(*p, f);
  const int n = L.size(), z0 = L.states();
  std::vector<double> y(static_cast<std::size_t>(n), 0.0);
  L.set(y.data(), m->home(), xdot0);
  p->initial_state(*s0, xdot0, f, y.data() + z0);  // LuGre bristles at their steady state
  const auto bristle_energy = [&](const double* yy) {
    double B = 0;
    const effects::EffectsLayout& Ly = p->layout();
    if (Ly.lugre >= 0)
      for (int i = 0; i < nq; ++i) B += 0.5 * e.actuated.sigma0 * std::pow(yy[z0 + Ly.lugre + i], 2);
    return B;  // the actuated bristles' (compared only when there are no passive ones)
  };
  const double E0 = L.energy(y.data());
  const JointVector q0 = s0->q;
  const double T0 = m->kinetic_energy(*s0, xdot0);
  IntegratorOptions opt;
  opt.method = OdeMethod::Bdf;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  CvodeIntegrator cv(n, &testing::OpenLoop::rhs, &L, opt);
  cv.reset(0.0, y.data());
  double worst = 0, W = 0, D_prev = 0, D_drop = 0;
  const double B0 = bristle_energy(y.data());
  for (int k = 1; k <= 60; ++k) {
    cv.advance(duration * k / 60.0, y.data());
    const double E = L.energy(y.data());
    const JointVector q = L.s->q;  // energy() set the state at x(t)
    W = y[static_cast<std::size_t>(n - 2)];
    const double work = f.dot(q - q0);
    worst = std::max(worst, std::abs(E - E0 - work + W));
    // The bristles' stored energy: integrated rate (B) equals the closed form for the actuated
    // block; the dissipated energy W - (B(t) - B(0)) never decreases.
    const double Bint = y[static_cast<std::size_t>(n - 1)];
    if (p->layout().passive < 0) {
      EXPECT_NEAR(Bint, bristle_energy(y.data()) - B0, 1e-9 * T0);
    }
    const double D = W - Bint;
    D_drop = std::max(D_drop, D_prev - D);
    D_prev = D;
  }
  ASSERT_GT(W, 0.05 * T0) << "friction dissipates too little to test: W " << W << ", T0 " << T0;
  EXPECT_LT(worst, 1e-7 * std::max(W, T0))
      << "energy balance off by " << worst << " J; W " << W << " J, T0 " << T0 << " J";
  EXPECT_LE(D_drop, 1e-9 * W) << "the dissipated energy decreased";
  ::testing::Test::RecordProperty("relative_balance_error", testing::sci(worst / std::max(W, T0)));
}

TEST_P(Friction, OpenLoopEnergyBalanceStribeck) {
  energy_balance(m_, testing::friction_everywhere(sc_, false), 0.3);
}

TEST_P(Friction, OpenLoopEnergyBalanceLuGre) {
  energy_balance(m_, testing::friction_everywhere(sc_, true), 0.3);
}

TEST_P(Friction, OpenLoopEnergyBalanceLuGreActuatedOnly) {
  PlantEffects e;
  e.actuated = testing::lugre_law(sc_.force, sc_.speed);
  energy_balance(m_, e, 0.3);
}

// The Stribeck curve written out here: b v + sign(v) (F_c + (F_s - F_c) exp(-(v / v_S)^2)).
double curve(const FrictionLaw& f, double v) {
  const double g =
      f.coulomb + (f.stiction - f.coulomb) * std::exp(-std::pow(v / f.stribeck_velocity, 2));
  return f.viscous * v + (v > 0 ? g : v < 0 ? -g : 0.0);
}

TEST_P(Friction, LuGreSteadyStateIsTheStribeckCurve) {
  const FrictionLaw law = testing::lugre_law(sc_.force, sc_.speed);
  FrictionLaw unsmoothed = law;
  unsmoothed.model = FrictionLaw::Model::Stribeck;
  unsmoothed.smoothing_velocity = 0.0;
  const double vs = law.stribeck_velocity;
  for (double r : {-3.0, -1.0, -0.2, 1e-3, 0.05, 0.5, 1.0, 2.0, 10.0}) {
    const double v = r * vs;
    SCOPED_TRACE("v = " + std::to_string(v));
    // dz/dt = v - sigma_0 |v| z / g(v) at constant v, from z = 0, by RK4 over 40 time constants.
    const double rate = law.sigma0 * std::abs(v) / law.stribeck(std::abs(v));
    const double h = 0.02 / rate;
    double z = 0;
    const auto zdot = [&](double zz) {
      double F, zd;
      effects::lugre_friction(law, &v, &zz, 1, &F, &zd);
      return zd;
    };
    for (int k = 0; k < 2000; ++k) {
      const double k1 = zdot(z), k2 = zdot(z + 0.5 * h * k1), k3 = zdot(z + 0.5 * h * k2),
                   k4 = zdot(z + h * k3);
      z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    double F, zd;
    effects::lugre_friction(law, &v, &z, 1, &F, &zd);
    const double expected = curve(law, v);
    EXPECT_NEAR(F, expected, 1e-10 * std::abs(expected));
    EXPECT_NEAR(zd, 0.0, 1e-10 * std::abs(v));
    double Fs;
    effects::stribeck_friction(unsmoothed, &v, 1, &Fs);
    EXPECT_NEAR(Fs, expected, 1e-12 * std::abs(expected));
    // The closed-form steady state agrees with the integrated one.
    double zss;
    effects::lugre_steady_state(law, &v, 1, &zss);
    EXPECT_NEAR(zss, z, 1e-10 * std::abs(zss));
  }
}

// The same through the plant: LuGre in the actuated joints started in steady sliding
// (initial_state) has zero bristle rates, and its friction power is sum_i curve(q_dot_i) q_dot_i.
TEST_P(Friction, LuGreSteadyStateThroughThePlant) {
  PlantEffects e;
  e.actuated = testing::lugre_law(sc_.force, sc_.speed);
  auto p = testing::effects_plant(m_, e);
  testing::MachineStates states(*m_, 99u);
  std::vector<double> z(static_cast<std::size_t>(p->state_size())),
      zdot(static_cast<std::size_t>(p->state_size()));
  for (int k = 0; k < 20; ++k) {
    testing::MachineState st = states.next();
    const JointVector no_force = JointVector::Zero(m_->nq());
    p->initial_state(*st.s, st.xdot, no_force, z.data());
    p->dynamics(0.0, *st.s, st.xdot, no_force, z.data(), zdot.data());
    const JointVector qdot = st.s->J * st.xdot;
    double expected = 0;
    for (int i = 0; i < m_->nq(); ++i) {
      EXPECT_NEAR(zdot[static_cast<std::size_t>(p->layout().lugre + i)], 0.0, 1e-12 * sc_.speed);
      expected += curve(e.actuated, qdot(i)) * qdot(i);
    }
    const effects::FrictionPower P = p->friction_power(*st.s, st.xdot, z.data());
    EXPECT_NEAR(P.actuated, expected, 1e-10 * std::abs(expected));
    EXPECT_NEAR(P.bristle_rate, 0.0, 1e-10 * std::abs(expected));
  }
}

INSTANTIATE_TEST_SUITE_P(Machines, Friction, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
