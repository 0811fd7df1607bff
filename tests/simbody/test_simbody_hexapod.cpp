// The hexapod's rigid-body prototype (core/machines/hexapod/, Kane in the twist) against its
// Simbody model (solvers/simbody/hexapod/): leg forces along H1 (by prescribed motion and by
// solving Simbody's forward dynamics), static forces at home, energies at our states, open-loop
// forward dynamics from home under the static forces and a perturbation, free motion's energy, and
// the legs' spin about their own axes, which our prototype takes as zero.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/plant.hpp"
#include "solvers/simbody/crosscheck.hpp"
#include "solvers/simbody/hexapod/simbody_hexapod.hpp"
#include "tests/machines/hexapod/hexapod_support.hpp"
#include "tests/support/crosscheck.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::hexapod {
namespace {

struct Plants {
  MachinePtr machine = testing::default_hexapod();
  RigidBodyPlant rigid{machine};
  SimbodyPlant simbody{machine};
  std::unique_ptr<Trajectory> h1 = machine->default_trajectory();
  const SimbodyHexapod& model() const {
    return dynamic_cast<const SimbodyHexapod&>(simbody.model());
  }
  // The legs' forces holding the platform at rest at home (our prototype's).
  JointVector static_forces() const {
    const auto s = machine->create_state();
    machine->kinematics(machine->home(), *s);
    return machine->prototype_inverse_dynamics(*s, TaskVector::Zero(6), TaskVector::Zero(6));
  }
};

TEST(HexapodSimbody, AssemblesAtHome) {
  const Plants p;
  const SimbodyAssemblyReport& a = p.simbody.model().assembly();
  EXPECT_LT(a.constraint_error, 1e-10);
  EXPECT_LT(a.platform_error, 1e-10);
  EXPECT_LT(a.leg_angle_error, 1e-10);
  EXPECT_GT(a.start_offset, 0.005);
  EXPECT_FALSE(p.simbody.model().description().empty());
}

// Along H1 at 100 Hz: every leg's force within 1e-9 (relative) of our prototype's, on both routes
// (prescribed slider motion, whose sign Simbody reports opposite to the applied force; and forward
// dynamics solved for f, which involves no prescribed motion); the prescribed motion moves the
// platform as H1 asks.
TEST(HexapodSimbody, LegForcesAlongH1Agree) {
  const Plants p;
  const ForceCrosscheck fc = crosscheck_forces(p.rigid, p.simbody, *p.h1, 2.0, 100.0);
  ASSERT_EQ(fc.t.size(), 201u);
  ASSERT_EQ(fc.rigid.front().size(), 6);
  // The legs' forces pass near zero along H1 (0.17 N at the least): each leg's difference is
  // also bounded by 1e-9 of that leg's peak |f|.
  Vec6 peak = Vec6::Zero(), diff = Vec6::Zero(), diff_solved = Vec6::Zero();
  for (std::size_t k = 0; k < fc.t.size(); ++k) {
    peak = peak.cwiseMax(Vec6(fc.rigid[k]).cwiseAbs());
    diff = diff.cwiseMax(Vec6(fc.simbody[k] - fc.rigid[k]).cwiseAbs());
    diff_solved = diff_solved.cwiseMax(Vec6(fc.simbody_solved[k] - fc.rigid[k]).cwiseAbs());
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(diff(i), 1e-9 * peak(i)) << "leg " << i + 1 << ", peak " << peak(i) << " N";
    EXPECT_LT(diff_solved(i), 1e-9 * peak(i)) << "leg " << i + 1;
  }
  EXPECT_GT(fc.min_abs_force_N, 0.1);
  EXPECT_LT(fc.max_rel_diff, 1e-9);
  EXPECT_LT(fc.max_rel_diff_solved, 1e-9);
  EXPECT_LT(fc.max_platform_acceleration_residual, 1e-9);
  RecordProperty("max_rel_diff_prescribed", testing::sci(fc.max_rel_diff));
  RecordProperty("max_rel_diff_solved", testing::sci(fc.max_rel_diff_solved));
  RecordProperty("max_abs_diff_N", testing::sci(fc.max_abs_diff_N));
  RecordProperty("peak_force_N", testing::sci(peak.maxCoeff()));
  RecordProperty("min_abs_force_N", testing::sci(fc.min_abs_force_N));
  RecordProperty("max_diff_of_peak",
                 testing::sci(std::max(diff.cwiseQuotient(peak).maxCoeff(),
                                       diff_solved.cwiseQuotient(peak).maxCoeff())));
}

// At rest at home the six legs share the weight alike (the machine's three-fold symmetry with
// pairs mirrored): about 18.89 N each, on both prototypes.
TEST(HexapodSimbody, StaticForcesAtHomeAgree) {
  const Plants p;
  const StaticCrosscheck sc = crosscheck_static(p.rigid, p.simbody);
  EXPECT_LT(sc.max_rel_diff, 1e-12);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(sc.simbody(i), 18.89, 0.01) << "leg " << i + 1;
  RecordProperty("static_force_simbody_N", testing::sci(sc.simbody(0)));
}

// Simbody's T and V at states set from ours (on H1 and off it, with H1's twists and others)
// equal our body-by-body energies; its constraints hold there, and the legs do not spin.
TEST(HexapodSimbody, EnergiesAndConstraintsAtOurStates) {
  const Plants p;
  const auto s = p.machine->create_state();
  int k = 0;
  for (const TrajectoryPoint& d : testing::hexapod_points(*p.machine)) {
    for (const double scale : {1.0, 7.0}) {
      TaskVector xdot = scale * d.v;
      xdot(3 + k % 3) += 0.4;  // a twist that is not H1's
      ++k;
      p.machine->kinematics(d.p, *s);
      const SimbodyEnergy e = p.simbody.model().energy(*s, xdot);
      const double T = p.machine->kinetic_energy(*s, xdot), V = p.machine->potential_energy(*s);
      EXPECT_NEAR(e.kinetic, T, 1e-12 * T);
      EXPECT_NEAR(e.potential, V, 1e-12 * std::abs(V));
      const SimbodyModel::ConstraintErrors ce = p.simbody.model().constraint_errors(*s, xdot);
      EXPECT_LT(ce.position, 1e-14);
      EXPECT_LT(ce.velocity, 1e-13);
    }
  }
}

// Open loop from rest at home under the static forces plus a small perturbation (up to 1.2 N per
// leg), 0.2 s: (a) both plants through CVODE (Adams, rtol 1e-10, atol 1e-12), where only the
// models differ; (b) Simbody on its own integrator (accuracy 1e-10) against ours on CVODE. The
// platform moves by millimetres and turns by milliradians; the legs keep zero spin.
TEST(HexapodSimbody, OpenLoopFromHomeAgrees) {
  const Plants p;
  const TaskSpace& space = p.machine->task_space();
  JointVector df(6);
  df << 1.0, -0.5, 0.8, -1.2, 0.6, -0.3;
  const JointVector f = p.static_forces() + df;
  const SliderForceSchedule forces = [f](double) { return f; };
  const std::vector<double> times = sample_times(0.2, 500.0);
  const TaskPose x0 = p.machine->home();
  const TaskVector v0 = TaskVector::Zero(6);
  const ForwardCrosscheckOptions opt;
  const OpenLoopRun r = integrate_open_loop(p.rigid, x0, v0, forces, times, opt.cvode);
  const OpenLoopRun sc = integrate_open_loop(p.simbody, x0, v0, forces, times, opt.cvode);
  const SimbodyLegSpinRun so =
      p.model().integrate_watching_spin(x0, v0, forces, times, opt.simbody);
  ASSERT_EQ(r.y.size(), times.size());
  ASSERT_EQ(so.run.samples.size(), times.size());
  LoopDifference same, own, moved;
  const OpenLoopState start = r.y.front();
  for (std::size_t k = 0; k < times.size(); ++k) {
    OpenLoopState y_own(13);
    y_own << so.run.samples[k].x, so.run.samples[k].xdot;
    const LoopDifference ds = loop_difference(space, sc.y[k], r.y[k]);
    const LoopDifference dow = loop_difference(space, y_own, r.y[k]);
    const LoopDifference dm = loop_difference(space, r.y[k], start);
    same.position = std::max(same.position, ds.position);
    same.rotation = std::max(same.rotation, ds.rotation);
    same.velocity = std::max(same.velocity, ds.velocity);
    same.angular_velocity = std::max(same.angular_velocity, ds.angular_velocity);
    own.position = std::max(own.position, dow.position);
    own.rotation = std::max(own.rotation, dow.rotation);
    own.velocity = std::max(own.velocity, dow.velocity);
    own.angular_velocity = std::max(own.angular_velocity, dow.angular_velocity);
    moved.position = std::max(moved.position, dm.position);
    moved.rotation = std::max(moved.rotation, dm.rotation);
    EXPECT_LT(so.run.samples[k].constraint_error, 1e-11);
  }
  EXPECT_GT(moved.position, 1e-4);  // the perturbation really moves the platform (m)
  EXPECT_GT(moved.rotation, 1e-4);  // and turns it (rad)
  EXPECT_LT(same.position, 1e-10);
  EXPECT_LT(same.rotation, 1e-9);
  EXPECT_LT(same.velocity, 1e-9);
  EXPECT_LT(same.angular_velocity, 1e-8);
  EXPECT_LT(own.position, 1e-9);
  EXPECT_LT(own.rotation, 1e-8);
  EXPECT_LT(own.velocity, 1e-8);
  EXPECT_LT(own.angular_velocity, 1e-7);
  EXPECT_LT(so.max_leg_spin, 1e-9);  // rad/s
  RecordProperty("moved_m", testing::sci(moved.position));
  RecordProperty("turned_rad", testing::sci(moved.rotation));
  RecordProperty("same_integrator_position_m", testing::sci(same.position));
  RecordProperty("same_integrator_rotation_rad", testing::sci(same.rotation));
  RecordProperty("own_integrator_position_m", testing::sci(own.position));
  RecordProperty("own_integrator_rotation_rad", testing::sci(own.rotation));
  RecordProperty("max_leg_spin_rad_s", testing::sci(so.max_leg_spin));
}

// The generic cross-check's open loop along H1 (the forces our inverse dynamics along H1, from
// H1's start), 0.2 s: as above.
TEST(HexapodSimbody, OpenLoopAlongH1Agrees) {
  const Plants p;
  const ForwardCrosscheck fc =
      crosscheck_forward(p.rigid, p.simbody, *p.h1, testing::forward_options(0.2, 500.0));
  testing::expect_forward_agreement(fc, {101, 1e-10, 1e-9, 1e-9, 1e-8, 1e-11});
  EXPECT_LT(fc.same_integrator_rotation, 1e-9);
  EXPECT_LT(fc.own_integrator_rotation, 1e-8);
  RecordProperty("own_integrator_rotation_rad", testing::sci(fc.own_integrator_rotation));
  RecordProperty("drift_from_h1_m", testing::sci(fc.max_drift_from_eq21));
}

// Free motion (f = 0) on Simbody's own integrator, thrown upward from near home and spun:
// Simbody's T + V is conserved and equals ours at its states; the legs' spin, zero at the start,
// stays zero (also along H1 under our inverse dynamics' forces).
TEST(HexapodSimbody, FreeMotionConservesEnergyAndTheLegsDoNotSpin) {
  const Plants p;
  const TaskSpace& space = p.machine->task_space();
  TaskVector dx(6), v0(6);
  dx << 0.01, -0.01, 0.0, 0.02, -0.03, 0.04;
  v0 << 0.1, -0.2, 1.2, 0.3, -0.2, 0.5;
  const TaskPose x0 = space.step(p.machine->home(), dx);
  const EnergyCrosscheck ec = crosscheck_energy(p.rigid, p.simbody, x0, v0, 0.25, 200.0);
  ASSERT_GT(ec.max_kinetic_J, 5.0);
  EXPECT_LT(ec.max_drift_J / ec.max_kinetic_J, 1e-8);
  EXPECT_LT(ec.max_model_diff_J, 1e-8);
  EXPECT_LT(ec.max_constraint_error, 1e-11);
  RecordProperty("relative_energy_drift", testing::sci(ec.max_drift_J / ec.max_kinetic_J));

  const int nq = p.machine->nq();
  const SliderForceSchedule none = [nq](double) { return JointVector::Zero(nq).eval(); };
  const SimbodyLegSpinRun free =
      p.model().integrate_watching_spin(x0, v0, none, sample_times(0.25, 200.0));
  EXPECT_LT(free.max_leg_spin, 1e-9);  // rad/s, against leg rates of about 1 rad/s
  const auto s = p.machine->create_state();
  const SliderForceSchedule along_h1 = [&](double t) {
    const TrajectoryPoint d = p.h1->sample(t);
    p.machine->kinematics(d.p, *s);
    return p.machine->prototype_inverse_dynamics(*s, d.v, d.a);
  };
  const TrajectoryPoint d0 = p.h1->sample(0.0);
  const SimbodyLegSpinRun run =
      p.model().integrate_watching_spin(d0.p, d0.v, along_h1, sample_times(0.3, 200.0));
  EXPECT_LT(run.max_leg_spin, 1e-9);
  RecordProperty("max_leg_spin_rad_s", testing::sci(std::max(free.max_leg_spin, run.max_leg_spin)));
}

// The lumped prototype (legs as two point masses, no inertia): Simbody needs an axial inertia for
// the legs' spins and gets a disc's of radius leg_radius (5 mm), with half of it transverse, which
// our lumped prototype does not have: the forces along H1 agree to that inertia's share only.
TEST(HexapodSimbody, LumpedPrototypeAgreesUpToTheLegRadiusFloor) {
  const MachinePtr lumped = testing::default_hexapod()->with_lumped_prototype();
  const RigidBodyPlant rigid(lumped);
  const SimbodyPlant simbody(lumped);
  const auto h1 = lumped->default_trajectory();
  const ForceCrosscheck fc = crosscheck_forces(rigid, simbody, *h1, 2.0, 50.0);
  double peak = 0, diff = 0;
  for (std::size_t k = 0; k < fc.t.size(); ++k) {
    peak = std::max(peak, fc.rigid[k].cwiseAbs().maxCoeff());
    diff = std::max(diff, (fc.simbody[k] - fc.rigid[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(diff, 1e-4 * peak);
  RecordProperty("lumped_max_diff_of_peak", testing::sci(diff / peak));
}

TEST(HexapodSimbody, IsRegisteredAndRefusesAnotherMachine) {
  EXPECT_TRUE(has_simbody_model("hexapod"));
  const auto model = pkmlab::make_simbody_model(testing::default_hexapod());
  EXPECT_NE(dynamic_cast<const SimbodyHexapod*>(model.get()), nullptr);
  EXPECT_THROW(hexapod::make_simbody_model(testing::paper_machine(), SimbodyModelOptions{}), Error);
  EXPECT_THROW(SimbodyHexapod(nullptr), Error);
}

}  // namespace
}  // namespace pkmlab::hexapod
