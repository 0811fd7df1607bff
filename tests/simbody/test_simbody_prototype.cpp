// The Simbody virtual prototype against our rigid-body prototype, state by state: assembly at
// home, the state set from (x, x_dot) satisfies Simbody's constraints, forward and inverse
// dynamics and energies agree to round-off, for several leg mass distributions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/plant.hpp"
#include "solvers/simbody/simbody_model.hpp"
#include "solvers/simbody/simbody_plant.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab::prc3 {
namespace {

using testing::paper_geometry;
using testing::RandomStates;
using testing::rel_err;

struct LegCase {
  const char* name;
  RigidBodyModel model;
};

// The paper's machine (Table 1) with the prototype's legs of the case.
std::shared_ptr<const Prc3Machine> machine_with(const RigidBodyModel& rb) {
  return Prc3Machine::make(MachineParams{}, rb, SimplifiedModel{});
}

std::unique_ptr<SimbodyModel> simbody_of(const RigidBodyModel& rb,
                                         const SimbodyModelOptions& options = {}) {
  return make_simbody_model(machine_with(rb), options);
}

std::vector<LegCase> leg_cases() {
  const Masses m;
  RigidBodyModel odd = RigidBodyModel::uniform_rods(m, 0.4, 9.807);
  odd.leg_com_fraction = 0.8;
  odd.leg_inertia = 0.02;
  RigidBodyModel no_inertia = RigidBodyModel::uniform_rods(m, 0.4, 9.807);
  no_inertia.leg_com_fraction = 0.3;
  no_inertia.leg_inertia = 0.0;  // a point-mass leg: the axial inertia is capped at 2 I_l = 0
  return {{"uniform_rods", RigidBodyModel::uniform_rods(m, 0.4, 9.807)},
          {"point_mass_legs_w058", RigidBodyModel::point_mass_legs(m, 0.58, 0.4, 9.807)},
          {"com_0_8_inertia_0_02", odd},
          {"com_0_3_no_inertia", no_inertia}};
}

// The paper's machine with the case's legs and its Simbody model (GetParam() is set before the
// fixture is constructed).
class SimbodyVsRigid : public ::testing::TestWithParam<LegCase> {
 protected:
  const std::shared_ptr<const Prc3Machine> m_ = machine_with(GetParam().model);
  const std::unique_ptr<SimbodyModel> sb_ = make_simbody_model(m_);
};

TEST_P(SimbodyVsRigid, AssemblesAtHome) {
  const SimbodyAssemblyReport& a = sb_->assembly();
  EXPECT_GT(a.start_offset, 1e-3);  // the Assembler really had to move the platform
  EXPECT_LT(a.constraint_error, 1e-12);
  EXPECT_LT(a.platform_error, 1e-12);
  EXPECT_LT(a.leg_angle_error, 1e-11);
}

TEST_P(SimbodyVsRigid, StateFromPlatformStateSatisfiesTheConstraints) {
  double worst_q = 0, worst_u = 0;
  testing::for_random_states(paper_geometry(), 61, 50, [&](const State& s, RandomStates& rs) {
    const auto e = sb_->constraint_errors(s, rs.vector(0.3));
    worst_q = std::max(worst_q, e.position);
    worst_u = std::max(worst_u, e.velocity);
  });
  EXPECT_LT(worst_q, 1e-14);  // m
  EXPECT_LT(worst_u, 1e-14);  // m/s
}

TEST_P(SimbodyVsRigid, ForwardDynamicsAgree) {
  const double worst = testing::worst_over_random_states(
      paper_geometry(), 62, 100, [&](const State& s, RandomStates& rs) {
        const Vec3 xdot = rs.vector(0.3), f = Vec3::Constant(-25.0) + rs.vector(20.0);
        return rel_err(sb_->forward_dynamics(s, xdot, f),
                       m_->prototype_forward_dynamics(s, xdot, f));
      });
  EXPECT_LT(worst, 1e-11);
  RecordProperty("max_relative_difference", testing::sci(worst));
}

TEST_P(SimbodyVsRigid, InverseDynamicsAgreeAlongEq21) {
  const Geometry g = paper_geometry();
  const HelixTrajectory traj(g.h0());
  double worst = 0, worst_solved = 0, worst_residual = 0;
  for (int k = 0; k <= 400; ++k) {
    const TrajectoryPoint d = traj.sample(0.005 * k);
    const State s = testing::state_at(g, d.p);
    const Vec3 fr = m_->prototype_inverse_dynamics(s, d.v, d.a);
    const SimbodyInverseDynamics id = sb_->inverse_dynamics(s, d.v, d.a);
    const Vec3 fs = sb_->inverse_dynamics_solved(s, d.v, d.a);
    // Componentwise relative difference (the forces stay near -25 N, far from zero).
    worst = std::max(worst, (id.f - fr).cwiseAbs().cwiseQuotient(fr.cwiseAbs()).maxCoeff());
    worst_solved =
        std::max(worst_solved, (fs - fr).cwiseAbs().cwiseQuotient(fr.cwiseAbs()).maxCoeff());
    worst_residual = std::max(worst_residual, id.platform_acceleration_residual);
  }
  EXPECT_LT(worst, 1e-8);  // the bound; observed ~1e-14
  EXPECT_LT(worst_solved, 1e-8);
  EXPECT_LT(worst_residual,
            1e-10);  // m/s^2: the prescribed slider motion moves the platform as asked
  RecordProperty("max_relative_difference_prescribed", testing::sci(worst));
  RecordProperty("max_relative_difference_solved", testing::sci(worst_solved));
}

TEST_P(SimbodyVsRigid, EnergiesAgree) {
  double worst_T = 0, worst_V = 0;
  testing::for_random_states(paper_geometry(), 63, 50, [&](const State& s, RandomStates& rs) {
    const Vec3 xdot = rs.vector(0.3);
    const SimbodyEnergy e = sb_->energy(s, xdot);
    const double T = m_->kinetic_energy(s, xdot), V = m_->potential_energy(s);
    worst_T = std::max(worst_T, std::abs(e.kinetic - T) / T);
    worst_V = std::max(worst_V, std::abs(e.potential - V) / std::abs(V));
  });
  EXPECT_LT(worst_T, 1e-12);
  EXPECT_LT(worst_V, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Legs, SimbodyVsRigid, ::testing::ValuesIn(leg_cases()),
                         [](const ::testing::TestParamInfo<LegCase>& i) {
                           return std::string(i.param.name);
                         });

TEST(SimbodyPlant, IsAPlantNamedSimbody) {
  const MachinePtr m = testing::paper_machine();
  const SimbodyPlant plant(m);
  const RigidBodyPlant rigid(m);
  EXPECT_EQ(plant.name(), "simbody");
  EXPECT_EQ(&plant.machine(), m.get());
  EXPECT_EQ(&plant.model().machine(), m.get());
  const auto s = m->create_state();
  plant.kinematics(m->home() + Vec3(0.01, -0.01, 0.02), *s);
  const Vec3 xdot(0.1, -0.2, 0.05), f(-20, -30, -25);
  EXPECT_LT(rel_err(plant.acceleration(*s, xdot, f), rigid.acceleration(*s, xdot, f)), 1e-11);
}

TEST(SimbodyPrototype, RefusesBadOptionsAndModels) {
  const RigidBodyModel rb = RigidBodyModel::uniform_rods(Masses{}, 0.4, 9.807);
  SimbodyModelOptions bad;
  bad.leg_radius = -0.01;
  EXPECT_THROW(simbody_of(rb, bad), ParameterError);
  // A non-physical prototype is refused: no machine (hence no Simbody model) is built from it
  // (the prototype's masses are the machine's).
  MachineParams negative;
  negative.masses.m_l = -1.0;
  EXPECT_THROW(make_simbody_model(Prc3Machine::make(negative, rb, SimplifiedModel{})),
               ParameterError);
  EXPECT_THROW(make_simbody_model(testing::paper_machine()->with_parameter("masses.m_l", -1.0)),
               ParameterError);
  // No machine at all, and the registry of Simbody models.
  EXPECT_THROW(make_simbody_model(MachinePtr{}), Error);
  EXPECT_TRUE(has_simbody_model("prc3"));
  EXPECT_FALSE(has_simbody_model("no_such_machine"));
}

TEST(SimbodyPrototype, SimbodyErrorsBecomePkmlabErrors) {
  const auto sb = make_simbody_model(testing::paper_machine());
  EXPECT_THROW(sb->integrate(sb->machine().home(), Vec3::Zero(), nullptr, {0.1, 0.05}), Error);
}

}  // namespace
}  // namespace pkmlab::prc3
