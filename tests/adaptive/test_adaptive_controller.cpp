// Slotine-Li adaptive control (core/controllers/adaptive.hpp) on every machine: with Gamma = 0
// it is PBRC with d = 0 (forces to round-off, the closed loop to integrator tolerance); its
// adaptation rate equals Gamma times the sensitivity of the power r^T f_x to theta^ (finite
// differences of the controller's own forces); the projection stops a rate leaving the box; the
// forced response holds theta^ during its lead.
#include <gtest/gtest.h>

#include <cmath>

#include "core/controllers/pbrc.hpp"
#include "solvers/tracking.hpp"
#include "tests/adaptive/adaptive_fixtures.hpp"
#include "tests/support/controls.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

using testing::desired_near;
using testing::for_states;
using testing::input_at;
using testing::MachineState;
using testing::MachineStates;
using testing::pbrc_design;

class AdaptiveOnMachine : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr truth() const { return default_machine(GetParam()); }
  MachinePtr model() const { return truth()->with_masses_scaled(0.8); }
  AdaptiveParams params(double gamma) const { return testing::adaptive_params(GetParam(), gamma); }
  PbrcParams pbrc0() const {
    PbrcParams p;
    p.K = pbrc_design(GetParam()).K;
    p.Lambda = pbrc_design(GetParam()).Lambda;
    p.d = 0.0;
    return p;
  }
};

TEST_P(AdaptiveOnMachine, GammaZeroForcesArePbrcWithoutRobustTerm) {
  const MachinePtr m = model();
  const AdaptiveController ad(m, params(0.0));
  const PassivityBasedRobustController pb(m, pbrc0());
  auto dad = ad.create_data();
  auto dpb = pb.create_data();
  ParamVector z = m->theta();
  ParamVector zdot = ParamVector::Constant(z.size(), 1.0);
  int k = 0;
  for_states(MachineStates(*m, 7), 200, [&](const MachineState& st, MachineStates& states) {
    ControlInput in = input_at(st, desired_near(st, states, 0.003, 0.05, 2.0), 0.01 * k);
    in.z = z.data();
    in.zdot = zdot.data();
    const JointVector fa = ad.joint_forces(in, *dad);
    in.z = nullptr;
    in.zdot = nullptr;
    const JointVector fp = pb.joint_forces(in, *dpb);
    ASSERT_EQ(fa.size(), m->nq());
    ASSERT_EQ(fp.size(), m->nq());
    EXPECT_LE((fa - fp).norm(), 1e-12 * std::max(1.0, fp.norm())) << k;
    for (Eigen::Index j = 0; j < zdot.size(); ++j) EXPECT_EQ(zdot(j), 0.0);
    ++k;
  });
}

TEST_P(AdaptiveOnMachine, RateIsGammaTimesPowerSensitivity) {
  // theta^'_j = Gamma_jj d(r^T f_x)/d theta^_j, f_x = J^T f, by central differences of the
  // forces in theta^ (f_x is linear in theta^: the difference is exact up to round-off).
  const MachinePtr m = model();
  AdaptiveParams p = params(0.05);
  p.projection = "none";
  const AdaptiveController ad(m, p);
  auto data = ad.create_data();
  int k = 0;
  for_states(MachineStates(*m, 11), 50, [&](const MachineState& st, MachineStates& states) {
    ControlInput in = input_at(st, desired_near(st, states, 0.003, 0.05, 2.0));
    // r = e_dot + Lambda e with e = x_d (-) x (on the machine's task space; R^3 x SO(3): the
    // rotation vector of R_d R^T) and e_dot = x_dot_d - x_dot, the controller's sliding variable.
    const TaskVector e = m->task_space().difference(in.desired.p, in.x);
    const TaskVector r = TaskVector(in.desired.v - in.xdot) + p.Lambda * e;
    ParamVector z = m->theta() * 1.1;
    ParamVector zdot = ParamVector::Zero(z.size());
    in.z = z.data();
    in.zdot = zdot.data();
    ad.joint_forces(in, *data);
    const ParamVector rate = zdot;
    for (Eigen::Index j = 0; j < z.size(); ++j) {
      const double h = 1e-3 * std::abs(z(j));
      ParamVector zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      in.zdot = nullptr;
      in.z = zp.data();
      const TaskMatrix Jt = st.s->J.transpose();
      const TaskVector fxp = mul(Jt, ad.joint_forces(in, *data));
      in.z = zm.data();
      const TaskVector fxm = mul(Jt, ad.joint_forces(in, *data));
      double power = 0;  // r^T (f_x+ - f_x-)
      for (Eigen::Index i = 0; i < r.size(); ++i) power += r(i) * (fxp(i) - fxm(i));
      const double sens = power / (2 * h);
      const double g = ad.gamma_diagonal()(j);
      EXPECT_NEAR(rate(j), g * sens, 1e-7 * std::max(1.0, std::abs(g * sens))) << k << " " << j;
      EXPECT_DOUBLE_EQ(g, 0.05 * m->theta()(j) * m->theta()(j));
    }
    ++k;
  });
}

TEST_P(AdaptiveOnMachine, ProjectionStopsRatesLeavingTheBox) {
  const MachinePtr m = model();
  const AdaptiveController ad(m, params(1.0));
  auto data = ad.create_data();
  int stopped = 0;
  int k = 0;
  for_states(MachineStates(*m, 3), 100, [&](const MachineState& st, MachineStates& states) {
    ControlInput in = input_at(st, desired_near(st, states, 0.01, 0.2, 2.0));
    // Every estimate on a face of the box: the lower one for even k, the upper for odd.
    ParamVector z = (k % 2 == 0) ? ad.lower() : ad.upper();
    ParamVector zdot = ParamVector::Zero(z.size());
    in.z = z.data();
    in.zdot = zdot.data();
    ad.joint_forces(in, *data);
    for (Eigen::Index j = 0; j < z.size(); ++j) {
      if (k % 2 == 0) {
        EXPECT_GE(zdot(j), 0.0);
      } else {
        EXPECT_LE(zdot(j), 0.0);
      }
      stopped += zdot(j) == 0.0;
    }
    // Beyond the box the forces are those at its face.
    ParamVector beyond = (k % 2 == 0) ? ParamVector(0.5 * ad.lower()) : ParamVector(2 * ad.upper());
    in.zdot = nullptr;
    const JointVector f_face = ad.joint_forces(in, *data);
    in.z = beyond.data();
    EXPECT_EQ(ad.joint_forces(in, *data), f_face);
    ++k;
  });
  EXPECT_GT(stopped, 0);
  for (Eigen::Index j = 0; j < m->theta().size(); ++j) {
    EXPECT_GT(ad.lower()(j), 0.0);  // masses stay physical
    EXPECT_DOUBLE_EQ(ad.lower()(j), 0.2 * m->theta()(j));
    EXPECT_DOUBLE_EQ(ad.upper()(j), 5.0 * m->theta()(j));
  }
}

TEST_P(AdaptiveOnMachine, GammaZeroLoopIsPbrcLoop) {
  const MachinePtr tr = truth();
  const RigidBodyPlant plant(tr);
  const auto traj = tr->default_trajectory();
  const AdaptiveController ad(model(), params(0.0));
  const PassivityBasedRobustController pb(model(), pbrc0());
  SimulationOptions o;
  o.t_end = 1.0;
  o.record_forces = false;
  o.integrator.rtol = 1e-10;
  o.integrator.atol = 1e-13;
  o.max_steps_per_second = 1e6;
  ClosedLoopSimulator sim;
  const SimulationResult a = sim.run(plant, ad, *traj, o);
  const SimulationResult b = sim.run(plant, pb, *traj, o);
  ASSERT_TRUE(a.ok) << a.failure_message;
  ASSERT_TRUE(b.ok) << b.failure_message;
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double emax = 0, diff = 0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    emax = std::max(emax, b.samples[k].e.cwiseAbs().maxCoeff());
    diff = std::max(diff, (a.samples[k].e - b.samples[k].e).cwiseAbs().maxCoeff());
  }
  // The loops differ only by the integrator's steps (three more states, constant here).
  EXPECT_LE(diff, 1e-6 * emax + 1e-11) << "e_max " << emax;
}

TEST_P(AdaptiveOnMachine, ForcedResponseHoldsTheEstimateDuringItsLead) {
  const MachinePtr tr = truth();
  const SimplifiedPlant plant(tr);
  const auto traj = tr->default_trajectory();
  const AdaptiveController ad(model(), params(0.05));
  SimulationOptions o = testing::exact_options(0.2);
  ClosedLoopSimulator sim;
  const TrackingOutcome out = run_tracking(sim, plant, ad, *traj, o, 1.0);
  ASSERT_TRUE(out.ok()) << out.failure_message();
  const SimulationResult& f = *out.forced;
  const int n = ad.state_size();
  ASSERT_EQ(f.states_per_sample, n);
  const ParamVector th0 = model()->theta();
  const std::size_t last = (f.samples.size() - 1) * static_cast<std::size_t>(n);
  // The same loop over the same lead without the hold: the estimate drifts during the lead.
  SimulationOptions free = o;
  free.t_start = -1.0;
  const SimulationResult drift = sim.run(plant, ad, *traj, free);
  ASSERT_TRUE(drift.ok) << drift.failure_message;
  double held0 = 0, drift0 = 0, moved = 0;
  for (int j = 0; j < n; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    // The run starts at theta^(0) exactly.
    EXPECT_EQ(out.run.states[sj], th0(j));
    held0 = std::max(held0, std::abs(f.states[sj] - th0(j)) / std::abs(th0(j)));
    drift0 = std::max(drift0, std::abs(drift.states[sj] - th0(j)) / std::abs(th0(j)));
    moved = std::max(moved, std::abs(f.states[last + sj] - th0(j)) / std::abs(th0(j)));
  }
  // At t = 0 the forced response's estimate is still theta^(0) (up to the output interpolation
  // across the step where adaptation starts), then it adapts; without the hold it would have
  // drifted during the lead.
  EXPECT_LE(held0, 1e-3 * moved);
  EXPECT_GT(moved, 0.0);
  EXPECT_GT(drift0, 100 * held0);
}

TEST(AdaptiveParams, RefusesBadValues) {
  const MachinePtr m = default_machine("prc3");
  AdaptiveParams p;
  p.gamma = -1;
  EXPECT_THROW(AdaptiveController(m, p), ParameterError);
  p = AdaptiveParams{};
  p.box_lower = 1.5;
  EXPECT_THROW(AdaptiveController(m, p), ParameterError);
  p = AdaptiveParams{};
  p.K = 0;
  EXPECT_THROW(AdaptiveController(m, p), ParameterError);
}

INSTANTIATE_TEST_SUITE_P(Machines, AdaptiveOnMachine, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
