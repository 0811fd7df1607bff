// Issue 20, one drive model (docs/MODEL.md section 7.3): the two-mass mode's motor side is the
// drive's own inertia moved out of the rigid body, so that (1) the machine's total inertia is the
// prototype's, at every pose, and (2) as the drive's stiffness grows (the mode's frequency to
// infinity at a fixed damping ratio) the two-mass plant's closed loop converges to the rigid
// plant's, at the rate of the spring's quasi-static deflection, f^-2.
//
// A machine that declares no drive inertia (the hexapod: the moving parts of its legs turn with
// the legs) has no motor side to move: the drive model is refused for it
// (Machine::without_drive_inertia and the plant factory throw, rather than add a mass), and its
// two-mass mode is the EffectsPlant's with a motor-side mass m_m given as such, added to the rigid
// body. For it (1) is that refusal and the initial state's equilibrium is checked with m_m added;
// (2)'s stiff limit is the rigid body with m_m locked to each joint (LockedMotorPlant below).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/controllers/idc.hpp"
#include "core/machines/registry.hpp"
#include "experiments/config/effects.hpp"
#include "experiments/config/simulation.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

class DriveModel : public ::testing::TestWithParam<std::string> {
 protected:
  // The 3-PRC: half the slider on the motor side; the Delta: all of the reflected drive.
  double fraction() const { return GetParam() == "prc3" ? 0.5 : 1.0; }
  // Whether the machine declares a drive inertia to move to the motor side.
  static bool has_drive(const Machine& m) {
    const DriveInertia d = m.drive_inertia();
    return !d.parameters.empty() && d.value > 0.0;
  }
  // For a machine without one: a motor-side mass of the joint's kind (2 kg on a slide,
  // 0.05 kg m^2 on a turn), added to the rigid body.
  static double added_motor_mass(const Machine& m) {
    return m.joints()[0].unit == "rad" ? 0.05 : 2.0;
  }
};

// The joint-space inertia J^-T M J^-1 of the prototype at p.
TaskMatrix joint_inertia(const Machine& m, const TaskPose& p) {
  const auto s = m.create_state();
  m.kinematics(p, *s);
  RigidBodyDynamics d;
  m.prototype_dynamics(*s, TaskVector::Zero(m.nv()), d);
  return s->J_inv.transpose() * d.M * s->J_inv;
}

// The stiff limit of a motor-side mass m_m added at each joint: the rigid machine with m_m
// locked to the joint. The motor side moves with the joint (q_ddot = J x_ddot + J_dot x_dot) and
// passes on f - m_m q_ddot, so that M x_ddot + h = J^T (f - m_m q_ddot):
//   (M + m_m J^T J) x_ddot = J^T (f - m_m J_dot x_dot) - h.
class LockedMotorPlant final : public Plant {
 public:
  LockedMotorPlant(MachinePtr m, double motor_mass) : m_(std::move(m)), mm_(motor_mass) {}
  const Machine& machine() const override { return *m_; }
  TaskVector acceleration(const KinematicState& s, const TaskVector& xdot,
                          const JointVector& f) const override {
    RigidBodyDynamics d;
    m_->prototype_dynamics(s, xdot, d);
    const Eigen::MatrixXd J = s.J;
    const Eigen::MatrixXd A = Eigen::MatrixXd(d.M) + mm_ * J.transpose() * J;
    const Eigen::VectorXd jdx = m_->jdot_times_xdot(s, xdot);
    const Eigen::VectorXd rhs =
        J.transpose() * (Eigen::VectorXd(f) - mm_ * jdx) - Eigen::VectorXd(d.h);
    return TaskVector(A.ldlt().solve(rhs));
  }
  std::string name() const override { return "rigid_locked_motor"; }

 private:
  MachinePtr m_;
  double mm_;
};

TEST_P(DriveModel, TheMotorSideIsMovedOutOfTheRigidBodyNotAdded) {
  const MachinePtr m = default_machine(GetParam());
  const DriveInertia drive = m->drive_inertia();
  if (!has_drive(*m)) {
    // Nothing to move: refused, for every fraction, by the machine and by the plant factory
    // (which would otherwise add a motor side that the rigid body still carries).
    for (const double f : {0.0, 0.5, 1.0}) {
      EXPECT_THROW((void)m->without_drive_inertia(f), Error) << "fraction " << f;
    }
    effects::PlantEffects e;
    e.mode.frequency_hz = 100.0;
    e.mode.damping_ratio = 0.05;
    e.mode.motor_fraction = fraction();
    EXPECT_THROW((void)make_effects_plant("rigid", m, e), Error);
    return;
  }
  ASSERT_GT(drive.value, 0.0);
  const double m_m = fraction() * drive.value;
  const MachinePtr body = m->without_drive_inertia(fraction());
  EXPECT_NEAR(body->drive_inertia().value, drive.value - m_m, 1e-12 * drive.value);
  // The rigid body without the motor side, plus the motor side on each joint, is the whole
  // machine: at home and at the trajectory's points.
  const auto traj = m->default_trajectory();
  for (const double t : {0.0, 0.3, 0.9, 1.7}) {
    const TaskPose p = traj->sample(t).p;
    const TaskMatrix diff = joint_inertia(*m, p) - joint_inertia(*body, p);
    EXPECT_LT((diff - m_m * TaskMatrix::Identity(m->nq(), m->nq())).norm(), 1e-9 * m_m)
        << "t = " << t << "\n"
        << diff;
  }
  // A fraction that leaves no valid rigid body is refused (the 3-PRC's slider keeps a mass).
  if (GetParam() == "prc3") {
    EXPECT_THROW((void)m->without_drive_inertia(1.0), ParameterError);
  }
  EXPECT_THROW((void)m->without_drive_inertia(1.5), ParameterError);
}

TEST_P(DriveModel, StartsInEquilibriumUnderTheWholeMachinesHoldingForce) {
  // At rest at home, the plant's initial state under the whole machine's holding force (what
  // the controllers' exact model commands): the motor side does not accelerate, nor does the
  // platform. The motor side's weight (the 3-PRC's slides are inclined) is held by the actuator.
  const MachinePtr m = default_machine(GetParam());
  // (Without a drive inertia: the motor side added, the whole machine the rigid body.)
  effects::PlantEffects e;
  e.mode.frequency_hz = 100.0;
  e.mode.damping_ratio = 0.05;
  if (has_drive(*m))
    e.mode.motor_fraction = fraction();
  else
    e.mode.motor_mass = added_motor_mass(*m);
  const auto plant = make_effects_plant("rigid", m, e);
  const auto* ep = dynamic_cast<const effects::EffectsPlant*>(plant.get());
  ASSERT_NE(ep, nullptr);
  if (GetParam() == "prc3") {
    EXPECT_GT(ep->effects().mode.motor_gravity.norm(), 1.0) << "the slides carry a weight";
  }
  const auto s = m->create_state();
  m->kinematics(m->home(), *s);
  const TaskVector rest = TaskVector::Zero(m->nv());
  const JointVector f_body = plant->machine().prototype_inverse_dynamics(*s, rest, rest);
  const JointVector f_whole = m->prototype_inverse_dynamics(*s, rest, rest);
  std::vector<double> z(static_cast<std::size_t>(plant->state_size())), zdot(z.size());
  plant->initial_state(*s, rest, f_body, z.data());
  const TaskVector xddot = plant->dynamics(0.0, *s, rest, f_whole, z.data(), zdot.data());
  const double scale = f_whole.cwiseAbs().maxCoeff() / ep->effects().mode.motor_mass;
  const int nq = m->nq();
  for (int i = 0; i < nq; ++i) {
    EXPECT_NEAR(zdot[static_cast<std::size_t>(ep->base_states() + ep->layout().mode + nq + i)],
                0.0, 1e-9 * scale)
        << "motor side " << i;
  }
  EXPECT_LT(xddot.norm(), 1e-9) << xddot.transpose();
}

TEST_P(DriveModel, StiffLimitConvergesToTheRigidPlantAtTheRateOfTheDeflection) {
  const MachinePtr m = default_machine(GetParam());
  const auto traj = m->default_trajectory();
  const InverseDynamicsController c(m);  // the exact model, continuous control
  SimulationOptions o;
  o.t_end = 0.5;
  o.record_forces = false;
  o.integrator.rtol = 1e-10;
  o.integrator.atol = 1e-13;
  ClosedLoopSimulator sim;
  // The stiff limit: the rigid machine (the motor side moved out of it locks back onto the
  // joint); for a machine without a drive inertia, the rigid machine with the added motor side
  // locked to each joint.
  const bool moved = has_drive(*m);
  const std::unique_ptr<Plant> limit =
      moved ? make_plant("rigid", m) : std::make_unique<LockedMotorPlant>(m, added_motor_mass(*m));
  const SimulationResult rigid = sim.run(*limit, c, *traj, o);
  ASSERT_TRUE(rigid.ok) << rigid.failure_message;
  std::vector<double> dev;
  // The realistic machines' modes (the Delta's 37.3 Hz; 100 Hz on the others).
  const double base_hz = GetParam() == "delta" ? 37.3 : 100.0;
  for (const double k : {1.0, 2.0, 4.0, 8.0}) {
    effects::PlantEffects e;
    e.mode.frequency_hz = k * base_hz;
    e.mode.damping_ratio = 0.2;
    if (moved)
      e.mode.motor_fraction = fraction();
    else
      e.mode.motor_mass = added_motor_mass(*m);
    const auto plant = make_effects_plant("rigid", m, e);
    const SimulationResult r = sim.run(*plant, c, *traj, o);
    ASSERT_TRUE(r.ok) << r.failure_message;
    ASSERT_EQ(r.samples.size(), rigid.samples.size());
    double d = 0.0;
    for (std::size_t i = 0; i < r.samples.size(); ++i)
      d = std::max(d, m->task_space()
                          .difference(r.samples[i].x, rigid.samples[i].x)
                          .cwiseAbs()
                          .maxCoeff());
    dev.push_back(d);
    RecordProperty("deviation_m_at_" + std::to_string(static_cast<int>(k)) + "x", testing::sci(d));
  }
  // Each doubling of the frequency divides the deviation by at least about 4 (the deflection
  // f_a / k with k = m_m (2 pi f)^2); the first doubling by 4 (order 2 +- 0.3). Measured: 1.96,
  // 1.98, 2.6 on the 3-PRC and 2.00 at each doubling on the Delta.
  for (std::size_t i = 1; i < dev.size(); ++i) {
    const double order = std::log2(dev[i - 1] / dev[i]);
    EXPECT_GT(order, 1.7) << "doubling " << i << ": " << dev[i - 1] << " -> " << dev[i];
    if (i == 1) {
      EXPECT_LT(order, 2.3) << dev[0] << " -> " << dev[1];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Machines, DriveModel, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
