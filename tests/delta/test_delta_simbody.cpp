// The Delta's rigid-body prototype against its Simbody model (solvers/simbody/delta/), a
// multibody model of the same bodies by an engine nobody here wrote: torques along D1 (by
// prescribed motion and by solving Simbody's forward dynamics), static torques at home, energies,
// open-loop forward dynamics, free motion, the bars' spin and the model's details that must not
// matter (the parallelogram's width) or must (the drive).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "solvers/simbody/crosscheck.hpp"
#include "solvers/simbody/delta/simbody_delta.hpp"
#include "tests/delta/delta_support.hpp"
#include "tests/support/crosscheck.hpp"

namespace pkmlab::delta {
namespace {

using testing::rel_err;

struct Plants {
  std::shared_ptr<const DeltaMachine> machine = testing::default_delta();
  RigidBodyPlant rigid{machine};
  SimbodyPlant simbody{machine};
  DeltaD1Trajectory d1;
};

TEST(DeltaSimbody, AssemblesAtHome) {
  const Plants p;
  const SimbodyAssemblyReport& a = p.simbody.model().assembly();
  EXPECT_LT(a.constraint_error, 1e-10);
  EXPECT_LT(a.platform_error, 1e-10);
  EXPECT_LT(a.leg_angle_error, 1e-10);
  EXPECT_GT(a.start_offset, 0.005);
}

// Along D1 at 100 Hz: each arm's torque within 1e-9 of that arm's peak |tau| on both routes
// (prescribed motion, whose sign Simbody reports opposite to the applied torque; and forward
// dynamics solved for tau, which involves no prescribed motion: their agreement checks the sign).
TEST(DeltaSimbody, TorquesAlongD1Agree) {
  const Plants p;
  const ForceCrosscheck fc = crosscheck_forces(p.rigid, p.simbody, p.d1, 2.0, 100.0);
  ASSERT_EQ(fc.t.size(), 201u);
  Vec3 peak = Vec3::Zero(), lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  Vec3 diff = Vec3::Zero(), diff_solved = Vec3::Zero();
  for (std::size_t k = 0; k < fc.t.size(); ++k) {
    peak = peak.cwiseMax(fc.rigid[k].cwiseAbs());
    lo = lo.cwiseMin(fc.rigid[k]);
    hi = hi.cwiseMax(fc.rigid[k]);
    diff = diff.cwiseMax((fc.simbody[k] - fc.rigid[k]).cwiseAbs());
    diff_solved = diff_solved.cwiseMax((fc.simbody_solved[k] - fc.rigid[k]).cwiseAbs());
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(diff(i), 1e-9 * peak(i)) << "arm " << i + 1 << ", peak " << peak(i) << " N m";
    EXPECT_LT(diff_solved(i), 1e-9 * peak(i)) << "arm " << i + 1;
    RecordProperty("tau" + std::to_string(i + 1) + "_range_Nm",
                   testing::sci(lo(i)) + " to " + testing::sci(hi(i)));
    RecordProperty("tau" + std::to_string(i + 1) + "_rel_diff",
                   testing::sci(std::max(diff(i), diff_solved(i)) / peak(i)));
  }
  EXPECT_LT(fc.max_platform_acceleration_residual, 1e-9);
}

TEST(DeltaSimbody, StaticTorquesAtHomeAgree) {
  const Plants p;
  const StaticCrosscheck sc = crosscheck_static(p.rigid, p.simbody);
  EXPECT_LT(sc.max_rel_diff, 1e-12);
  RecordProperty("static_torque_simbody_Nm", testing::sci(sc.simbody(0)));
}

// Simbody's T and V at states set from ours equal our body-by-body energies, and its
// constraints hold there.
TEST(DeltaSimbody, EnergiesAndConstraintsAtOurStates) {
  const Plants p;
  testing::RandomStates rs(30);
  const auto s = p.machine->create_state();
  for (int k = 0; k < 30; ++k) {
    const Vec3 xdot = rs.vector(1.5);
    p.machine->kinematics(rs.position(), *s, SingularityLimits{});
    const SimbodyEnergy e = p.simbody.model().energy(*s, xdot);
    const double T = p.machine->kinetic_energy(*s, xdot), V = p.machine->potential_energy(*s);
    EXPECT_NEAR(e.kinetic, T, 1e-12 * T);
    EXPECT_NEAR(e.potential, V, 1e-12 * std::abs(V));
    const SimbodyModel::ConstraintErrors ce = p.simbody.model().constraint_errors(*s, xdot);
    EXPECT_LT(ce.position, 1e-14);
    EXPECT_LT(ce.velocity, 1e-13);
  }
}

// Open loop from the state of D1 at t = 0 under tau(t) = our inverse dynamics along D1, 0.3 s:
// (a) both plants on CVODE (Adams, rtol 1e-10, atol 1e-12): the models agree to round-off, so
// the difference is far below the integrator's tolerance; (b) Simbody on its own integrator
// (accuracy 1e-10) against ours on CVODE: each within its tolerance of the truth.
TEST(DeltaSimbody, OpenLoopForwardDynamicsAgree) {
  const Plants p;
  const ForwardCrosscheck fc =
      crosscheck_forward(p.rigid, p.simbody, p.d1, pkmlab::testing::forward_options(0.3, 500.0));
  // The platform moves by 0.2 m.
  pkmlab::testing::expect_forward_agreement(fc, {151, 1e-10, 1e-9, 1e-8, 1e-7, 1e-11});
  RecordProperty("drift_from_d1_m", testing::sci(fc.max_drift_from_eq21));
}

// Free motion (tau = 0) on Simbody's own integrator from home with an upward velocity: Simbody's
// T + V is conserved and equals ours at its states; the bars' spin, zero at the start, stays zero.
TEST(DeltaSimbody, FreeMotionConservesEnergyAndTheBarsDoNotSpin) {
  const Plants p;
  const Vec3 x0 = p.machine->home() + Vec3(0.01, -0.01, 0.0), v0(0.2, -0.1, 0.6);
  const EnergyCrosscheck ec = crosscheck_energy(p.rigid, p.simbody, x0, v0, 0.35, 200.0);
  ASSERT_GT(ec.max_kinetic_J, 0.5);
  EXPECT_LT(ec.max_drift_J / ec.max_kinetic_J, 1e-8);
  EXPECT_LT(ec.max_model_diff_J, 1e-8);
  EXPECT_LT(ec.max_constraint_error, 1e-11);
  RecordProperty("relative_energy_drift", testing::sci(ec.max_drift_J / ec.max_kinetic_J));

  const auto& model = dynamic_cast<const SimbodyDelta&>(p.simbody.model());
  const auto s = p.machine->create_state();
  const SliderForceSchedule along_d1 = [&](double t) {
    const TrajectoryPoint d = p.d1.sample(t);
    p.machine->kinematics(d.p, *s, SingularityLimits{});
    return p.machine->prototype_inverse_dynamics(*s, d.v, d.a);
  };
  const TrajectoryPoint d0 = p.d1.sample(0.0);
  const SimbodySpinRun run =
      model.integrate_watching_spin(d0.p, d0.v, along_d1, sample_times(0.3, 200.0));
  EXPECT_LT(run.max_bar_spin, 1e-9);  // rad/s, against bar rates of about 1 rad/s
  RecordProperty("max_bar_spin_rad_s", testing::sci(run.max_bar_spin));
}

// What must not enter (the parallelogram's width) and what must (c, the drive, the lumped bars):
// Simbody agrees with our prototype for each, and for the lumped bars with the simplified model.
TEST(DeltaSimbody, ModelVariantsAgree) {
  testing::RandomStates rs(31);
  const auto base = testing::default_delta();
  struct Variant {
    MachinePtr machine;
    double half_width;
  };
  const Variant variants[] = {
      {base, 0.02},
      {base, 0.15},
      {testing::delta_with("prototype.forearm_com_fraction", 0.3), 0.05},
      {testing::delta_with("drive.gearbox_inertia", 0.0), 0.05},  // no rotor at all
      {testing::delta_with("drive.motor_inertia", 3e-4), 0.05},
      {base->with_lumped_prototype(), 0.05},  // axial inertia 0: the leg_radius floor
  };
  for (const Variant& v : variants) {
    const auto m = std::dynamic_pointer_cast<const DeltaMachine>(v.machine);
    const SimbodyDelta sim(m, SimbodyModelOptions{}, SimbodyDeltaOptions{v.half_width});
    const auto s = m->create_state();
    for (int k = 0; k < 10; ++k) {
      const Vec3 xdot = rs.vector(1.5), xddot = rs.vector(10.0);
      m->kinematics(rs.position(), *s, SingularityLimits{});
      const Vec3 ours = m->prototype_inverse_dynamics(*s, xdot, xddot);
      EXPECT_LT(rel_err(sim.inverse_dynamics(*s, xdot, xddot).f, ours), 1e-11);
      EXPECT_LT(rel_err(sim.forward_dynamics(*s, xdot, ours), xddot), 1e-10);
    }
  }
  const MachinePtr lumped = base->with_lumped_prototype();
  const SimbodyDelta sim(std::dynamic_pointer_cast<const DeltaMachine>(lumped));
  const auto s = base->create_state();
  for (int k = 0; k < 10; ++k) {
    const Vec3 xdot = rs.vector(1.5), xddot = rs.vector(10.0);
    base->kinematics(rs.position(), *s, SingularityLimits{});
    EXPECT_LT(rel_err(sim.inverse_dynamics(*s, xdot, xddot).f,
                      base->simplified_inverse_dynamics(*s, xdot, xddot)),
              1e-11);
  }
}

TEST(DeltaSimbody, RegistryBuildsTheDeltaModel) {
  EXPECT_TRUE(has_simbody_model("delta"));
  const auto model = make_simbody_model(testing::default_delta());
  EXPECT_NE(dynamic_cast<const SimbodyDelta*>(model.get()), nullptr);
}

}  // namespace
}  // namespace pkmlab::delta
