// Shared fixtures of the 3-PRC tests: the paper's machine (Table 1, legs as uniform rods, the
// model's w = 0.58) and reproducible random states in a box around its home.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "core/machines/prc3/prc3_machine.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::testing {

inline prc3::Geometry paper_geometry() { return prc3::Geometry::make(prc3::MachineParams{}); }

// Table 1; the prototype's legs are uniform rods (c = 1/2, I = m_l l^2 / 12); the simplified
// model has w = 0.58 and the consistent reading of M_l.
inline std::shared_ptr<const prc3::Prc3Machine> paper_machine() {
  static const auto m = prc3::Prc3Machine::make(
      prc3::MachineParams{}, prc3::RigidBodyModel::uniform_rods(prc3::Masses{}, 0.4, 9.807),
      prc3::SimplifiedModel{});
  return m;
}

// The paper's machine with its simplified model at w (and the M_l reading r) and every mass
// times `factor`: the controllers' model.
inline MachinePtr paper_model(double factor = 1.0, double w = 0.58,
                              prc3::MlReading r = prc3::MlReading::Consistent) {
  prc3::MachineParams mp;
  mp.masses = prc3::Masses{}.scaled(factor);
  prc3::SimplifiedModel sm;
  sm.mass_factor_w = w;
  sm.ml_reading = r;
  return prc3::Prc3Machine::make(mp, prc3::RigidBodyModel::uniform_rods(mp.masses, 0.4, 9.807), sm);
}

// A 3-PRC kinematic state at p (default singularity limits).
inline prc3::State state_at(const prc3::Geometry& g, const Vec3& p) {
  prc3::State s;
  prc3::compute_kinematics(g, p, s);
  return s;
}

// Random platform positions within a box around home that the machine reaches (away from
// singularities), and random velocities of magnitude up to 0.3 m/s. Seeded: reproducible.
struct RandomStates {
  explicit RandomStates(unsigned seed) : rng(seed) {}
  Vec3 position(const prc3::Geometry& g) { return position(g.home()); }
  Vec3 position(const Vec3& home) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return home + Vec3(0.06 * u(rng), 0.04 * u(rng), 0.06 * u(rng));
  }
  Vec3 vector(double scale) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return scale * Vec3(u(rng), u(rng), u(rng));
  }
  std::mt19937_64 rng;
};

// Calls f(s, rs) n times, rs = RandomStates(seed) and s the kinematic state at a fresh
// rs.position(g) (default singularity limits); f may draw more from rs (a velocity, an
// acceleration) after the position.
template <class F>
void for_random_states(const prc3::Geometry& g, unsigned seed, int n, F&& f) {
  RandomStates rs(seed);
  for (int k = 0; k < n; ++k) {
    prc3::State s;
    prc3::compute_kinematics(g, rs.position(g), s);
    f(static_cast<const prc3::State&>(s), rs);
  }
}

// The largest of err(s, rs) (a double) over the states of for_random_states.
template <class F>
double worst_over_random_states(const prc3::Geometry& g, unsigned seed, int n, F&& err) {
  double worst = 0;
  for_random_states(g, seed, n, [&](const prc3::State& s, RandomStates& rs) {
    const double e = err(s, rs);
    worst = std::max(worst, e);
  });
  return worst;
}

// One of a machine's two models (its pair of members, e.g. &Machine::prototype_inverse_dynamics
// and &Machine::prototype_forward_dynamics): forward(s, x_dot, inverse(s, x_dot, x_ddot)) is x_ddot
// to 1e-12 relative, at n states of for_random_states(seed) with random x_dot (components up to
// 0.3 m/s) and x_ddot (up to 3 m/s^2).
template <class Inverse, class Forward>
void expect_forward_inverts_inverse(const Machine& m, Inverse inverse, Forward forward,
                                    unsigned seed, int n) {
  for_random_states(paper_geometry(), seed, n, [&](const prc3::State& s, RandomStates& rs) {
    const Vec3 xdot = rs.vector(0.3), xddot = rs.vector(3.0);
    const Vec3 f = (m.*inverse)(s, xdot, xddot);
    EXPECT_LT(rel_err((m.*forward)(s, xdot, f), xddot), 1e-12);
  });
}

}  // namespace pkmlab::testing
