// The two prototypes over time: forward dynamics from the same state with the same forces, energy
// conservation of Simbody's model with zero actuator force, and the static forces at home.
#include <gtest/gtest.h>

#include <cmath>

#include "core/machines/prc3/helix.hpp"
#include "core/plant.hpp"
#include "solvers/simbody/crosscheck.hpp"
#include "tests/support/crosscheck.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

// The paper's machine, legs as uniform rods, on both plants.
struct Plants {
  MachinePtr truth = testing::paper_machine();
  RigidBodyPlant rigid{truth};
  SimbodyPlant simbody{truth};
  HelixTrajectory traj{testing::paper_geometry().h0()};
};

// Open loop from x_d(0), x_dot_d(0) under f(t) = our inverse dynamics along Eq. 21, 0.2 s.
// (a) both plants through CVODE (Adams, rtol 1e-10, atol 1e-12): only the models differ, and
//     they agree to round-off, so the difference is at the integrator's own tolerance;
// (b) Simbody on its own Runge-Kutta-Merson integrator (accuracy 1e-10, constraint tolerance
//     1e-12) against ours on CVODE: two integrators, each within its tolerance of the truth.
TEST(SimbodyCrosscheck, ForwardDynamicsAgreeOver02s) {
  const Plants p;
  // The platform moves by centimetres and 0.1 m/s over the run. Observed: (a) ~1e-15 m (the two
  // models agree to round-off, so CVODE takes the same steps); (b) ~2e-11 m and ~1.4e-10 m/s.
  testing::expect_forward_agreement(
      crosscheck_forward(p.rigid, p.simbody, p.traj, testing::forward_options(0.2, 500.0)),
      {101, 1e-11, 1e-10, 1e-9, 1e-8, 1e-11});
}

// Free motion (f = 0), thrown upward from near home so that the machine neither falls into the
// singularity nor stays still: Simbody's T + V on its own integrator (accuracy 1e-10) drifts by
// less than 1e-8 of the largest kinetic energy reached, and it equals our T + V at every state.
TEST(SimbodyCrosscheck, EnergyIsConservedWithZeroActuatorForce) {
  const Plants p;
  const EnergyCrosscheck ec =
      crosscheck_energy(p.rigid, p.simbody, p.truth->home() + Vec3(0.01, 0.0, -0.01),
                        Vec3(0.1, 0.6, -0.2), 0.35, 200.0);
  ASSERT_GT(ec.max_kinetic_J, 0.05);  // energy is really exchanged
  EXPECT_LT(ec.max_drift_J / ec.max_kinetic_J, 1e-8)
      << "drift " << ec.max_drift_J << " J, T_max " << ec.max_kinetic_J << " J";
  EXPECT_LT(ec.max_model_diff_J, 1e-9);  // J
  EXPECT_LT(ec.max_constraint_error, 1e-11);
  RecordProperty("relative_energy_drift", testing::sci(ec.max_drift_J / ec.max_kinetic_J));
}

// At rest at home statics splits each leg 50/50 for legs with the centre of mass at mid-length:
// f_i = -m_s g sin(alpha) + ... = -25.14 N on both prototypes (MODEL.md section 3).
TEST(SimbodyCrosscheck, StaticForcesAtHome) {
  const Plants p;
  const StaticCrosscheck sc = crosscheck_static(p.rigid, p.simbody);
  EXPECT_LT(sc.max_rel_diff, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sc.simbody(i), -25.14, 0.005);
}

TEST(SimbodyCrosscheck, ForcesAlongEq21) {
  const Plants p;
  const ForceCrosscheck fc = crosscheck_forces(p.rigid, p.simbody, p.traj, 2.0, 100.0);
  ASSERT_EQ(fc.t.size(), 201u);
  EXPECT_LT(fc.max_rel_diff, 1e-8);
  EXPECT_LT(fc.max_rel_diff_solved, 1e-8);
  EXPECT_GT(fc.min_abs_force_N, 1.0);  // the relative difference is well defined
}

}  // namespace
}  // namespace pkmlab
