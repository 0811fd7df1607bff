// The sampled-data margin (solvers/sampled_margin.hpp, docs/MODEL.md section 5.12) against a
// closed form. Inverse dynamics control on its own exact model (the simplified plant) without
// gravity, holding a point: linearised at rest, every nonlinear term cancels or is quadratic in
// the velocity, so each axis is the double integrator x_ddot = u under the held command
// u_k = -K_p x_m - K_d v_m, with (x_m, v_m) the reading of `delay` periods ago and v_m the exact
// rate, the backward difference or its first-order filter. The recurrence of that scalar loop is
// written out below on its own (no plant, no controller, no differences) and its matrix built
// column by column from unit vectors; the margin's one-period map must have the same eigenvalues
// (each three times, one per axis; the map's extra entries, readings never read again, only add
// zeros), and the same spectral radius.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "core/controllers/idc.hpp"
#include "core/machines/hexapod/hexapod_machine.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/plant.hpp"
#include "core/trajectories/hold.hpp"
#include "solvers/sampled_margin.hpp"

namespace pkmlab {
namespace {

using Velocity = effects::SampledSensing::Velocity;

struct Case {
  const char* name;
  int delay;
  Velocity velocity;
  double omega_hz, zeta, filter_hz;
};

// One axis's loop as a recurrence on (x, v, the last D readings' x and v, and with the filter its
// state).
Eigen::MatrixXd scalar_loop(const Case& c, double T) {
  const int D = c.delay + 2;  // readings kept: enough for the difference at the delay
  const bool filter = c.velocity == Velocity::Filter;  // only then is there a filter state
  const int n = 2 + 2 * D + (filter ? 1 : 0);
  const double kp = std::pow(2 * kPi * c.omega_hz, 2), kd = 2 * c.zeta * 2 * kPi * c.omega_hz;
  const double a = std::exp(-2 * kPi * c.filter_hz * T);
  const auto step = [&](const Eigen::VectorXd& s) {
    const double x = s(0), v = s(1);
    // The readings, newest first: this instant's, then the kept ones.
    std::vector<double> rx{x}, rv{v};
    for (int j = 0; j < D; ++j) rx.push_back(s(2 + j)), rv.push_back(s(2 + D + j));
    const double phi = filter ? s(n - 1) : 0.0;
    const auto d = static_cast<std::size_t>(c.delay);
    const double xm = rx[d];
    const double diff = (rx[d] - rx[d + 1]) / T;
    double vm = 0, phi_next = phi;
    if (c.velocity == Velocity::Exact) vm = rv[d];
    if (c.velocity == Velocity::Difference) vm = diff;
    if (c.velocity == Velocity::Filter) vm = phi_next = a * phi + (1 - a) * diff;
    const double u = -kp * xm - kd * vm;
    Eigen::VectorXd out(n);
    out(0) = x + T * v + 0.5 * T * T * u;
    out(1) = v + T * u;
    for (int j = 0; j < D; ++j) out(2 + j) = rx[static_cast<std::size_t>(j)];
    for (int j = 0; j < D; ++j) out(2 + D + j) = rv[static_cast<std::size_t>(j)];
    if (filter) out(n - 1) = phi_next;
    return out;
  };
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j) A.col(j) = step(Eigen::VectorXd::Unit(n, j));
  return A;
}

class MarginClosedForm : public ::testing::TestWithParam<Case> {};

// The map of IDC on `plant` (its own exact model, no gravity) holding `hold`, against the scalar
// loop's eigenvalues, each `axes` times.
void expect_double_integrator_loops(const Case& c, const Plant& plant, const Controller& idc,
                                    const Trajectory& hold, int axes) {
  SimulationOptions o;
  o.mode = ControlMode::Sampled;
  o.control_rate_hz = 1000.0;
  o.t_end = 1.0;
  o.sensor.sampled.on = true;
  o.sensor.sampled.delay_periods = c.delay;
  o.sensor.sampled.velocity = c.velocity;
  o.sensor.sampled.filter_hz = c.filter_hz;
  const double T = 1.0 / o.control_rate_hz;

  const Eigen::MatrixXd Phi = one_period_map(plant, idc, hold, o, 0.5);
  const Eigen::VectorXcd got = Eigen::EigenSolver<Eigen::MatrixXd>(Phi, false).eigenvalues();
  const Eigen::VectorXcd want =
      Eigen::EigenSolver<Eigen::MatrixXd>(scalar_loop(c, T), false).eigenvalues();
  // Every non-zero eigenvalue of the scalar loop is one of the map's, once per axis.
  for (Eigen::Index k = 0; k < want.size(); ++k) {
    if (std::abs(want(k)) < 1e-2) continue;
    int close = 0;
    for (Eigen::Index j = 0; j < got.size(); ++j) close += std::abs(got(j) - want(k)) < 1e-5;
    EXPECT_GE(close, axes) << "eigenvalue " << want(k) << " of the scalar loop";
  }
  // And nothing else: each of the map's non-zero eigenvalues is one of the scalar loop's.
  for (Eigen::Index j = 0; j < got.size(); ++j) {
    if (std::abs(got(j)) < 1e-2) continue;
    double nearest = INFINITY;
    for (Eigen::Index k = 0; k < want.size(); ++k)
      nearest = std::min(nearest, std::abs(got(j) - want(k)));
    EXPECT_LT(nearest, 1e-5) << "eigenvalue " << got(j) << " of the map";
  }
  const SampledMargin m = sampled_margin(plant, idc, hold, o);
  ASSERT_TRUE(m.computed) << m.note;
  EXPECT_NEAR(m.spectral_radius, want.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(m.stable(), want.cwiseAbs().maxCoeff() < 1.0);
  if (std::string(c.name).find("unstable") != std::string::npos) {
    EXPECT_GT(want.cwiseAbs().maxCoeff(), 1.0) << "the case is meant to be unstable";
  }
  ::testing::Test::RecordProperty("spectral_radius", std::to_string(m.spectral_radius));
}

TEST_P(MarginClosedForm, EigenvaluesOfTheDoubleIntegratorLoop) {
  const Case& c = GetParam();
  prc3::MachineParams mp;
  mp.g = 0.0;
  prc3::SimplifiedModel sm;
  sm.g = 0.0;
  const auto machine =
      prc3::Prc3Machine::make(mp, prc3::RigidBodyModel::uniform_rods(mp.masses, mp.l, 0.0), sm);
  const SimplifiedPlant plant(machine);
  const InverseDynamicsController idc(machine, IdcGains{2 * kPi * c.omega_hz, c.zeta});
  const HoldTrajectory hold(machine->home() + Vec3(0.01, -0.02, 0.005), 1.0);
  expect_double_integrator_loops(c, plant, idc, hold, 3);
}

// The same on the hexapod, whose pose lives on R^3 x SO(3): the map is taken in local
// coordinates (a chart at the held pose), and each of the six task-space directions, the three
// rotations included, is the same double-integrator loop.
TEST_P(MarginClosedForm, EigenvaluesOfTheDoubleIntegratorLoopOnSE3) {
  const Case& c = GetParam();
  const MachinePtr machine =
      hexapod::make(ParameterSet(hexapod::parameter_specs()))->with_parameter("machine.g", 0.0);
  const SimplifiedPlant plant(machine);
  const InverseDynamicsController idc(machine, IdcGains{2 * kPi * c.omega_hz, c.zeta});
  TaskVector off(6);
  off << 0.01, -0.02, 0.005, 0.05, -0.03, 0.08;
  const HoldTrajectory hold(machine->task_space().step(machine->home(), off), machine->task_space(),
                            1.0);
  expect_double_integrator_loops(c, plant, idc, hold, 6);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MarginClosedForm,
    ::testing::Values(Case{"exact_delay0", 0, Velocity::Exact, 40.0, 0.3, 0.0},
                      Case{"exact_delay2", 2, Velocity::Exact, 40.0, 0.3, 0.0},
                      Case{"difference_delay1", 1, Velocity::Difference, 30.0, 0.7, 0.0},
                      Case{"filter_delay1", 1, Velocity::Filter, 30.0, 0.7, 200.0},
                      // Gains the delay destabilises: the closed form's radius above 1.
                      Case{"filter_delay2_unstable", 2, Velocity::Filter, 90.0, 0.2, 200.0}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

// Continuous control has no sampled-data margin, and says so.
TEST(Margin, ContinuousControlHasNone) {
  prc3::MachineParams mp;
  const auto machine = prc3::Prc3Machine::make(
      mp, prc3::RigidBodyModel::uniform_rods(mp.masses, mp.l, mp.g), prc3::SimplifiedModel{});
  const SimplifiedPlant plant(machine);
  const InverseDynamicsController idc(machine);
  const HoldTrajectory hold(machine->home(), 1.0);
  const SampledMargin m = sampled_margin(plant, idc, hold, SimulationOptions{});
  EXPECT_FALSE(m.computed);
  EXPECT_FALSE(m.stable());
  EXPECT_NE(m.note.find("continuous"), std::string::npos) << m.note;
}

}  // namespace
}  // namespace pkmlab
