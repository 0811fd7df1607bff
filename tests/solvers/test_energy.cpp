// The rigid-body prototype with zero actuator force conserves T + V when integrated by CVODE:
// the strongest single test of its equations of motion (MODEL.md section 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/machine.hpp"
#include "solvers/cvode_integrator.hpp"
#include "tests/support/fixtures.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

// The paper's machine with its legs' centre of mass at fraction c (uniform-rod inertia), in free
// motion: x_ddot = M^-1 (0 - h).
struct FreeMotion {
  explicit FreeMotion(double c)
      : machine(testing::paper_machine()->with_parameter("prototype.leg_com_fraction", c)),
        s(machine->create_state()) {}
  MachinePtr machine;
  std::unique_ptr<KinematicState> s;

  static void rhs(void* ctx, double, const double* y, double* ydot) {
    auto& self = *static_cast<FreeMotion*>(ctx);
    const Vec3 x(y[0], y[1], y[2]), xdot(y[3], y[4], y[5]);
    self.machine->kinematics(x, *self.s);
    const Vec3 xddot = self.machine->prototype_forward_dynamics(*self.s, xdot, Vec3::Zero());
    for (int k = 0; k < 3; ++k) {
      ydot[k] = xdot(k);
      ydot[3 + k] = xddot(k);
    }
  }
  double energy(const double* y) {
    const Vec3 x(y[0], y[1], y[2]), xdot(y[3], y[4], y[5]);
    machine->kinematics(x, *s);
    return machine->kinetic_energy(*s, xdot) + machine->potential_energy(*s);
  }
};

struct EnergyCase {
  const char* name;
  double c;           // leg centre-of-mass fraction
  double vx, vy, vz;  // initial velocity (m/s) at home + (0.01, 0, -0.01)
  double duration;    // s: short enough to stay away from the singularity
  OdeMethod method;
};

class EnergyConservation : public ::testing::TestWithParam<EnergyCase> {};

TEST_P(EnergyConservation, DriftIsAtTheIntegratorsTolerance) {
  const EnergyCase& c = GetParam();
  FreeMotion sys(c.c);
  IntegratorOptions opt;
  opt.method = c.method;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  CvodeIntegrator cv(6, &FreeMotion::rhs, &sys, opt);
  const Vec3 home = sys.machine->home();
  double y[6] = {home.x() + 0.01, home.y(), home.z() - 0.01, c.vx, c.vy, c.vz};
  const double E0 = sys.energy(y);
  cv.reset(0.0, y);
  double worst = 0, T_max = 0;
  for (int k = 1; k <= 100; ++k) {
    cv.advance(c.duration * k / 100.0, y);
    const double E = sys.energy(y);
    worst = std::max(worst, std::abs(E - E0));
    const Vec3 xdot(y[3], y[4], y[5]);
    T_max = std::max(T_max, sys.machine->kinetic_energy(*sys.s, xdot));
  }
  ASSERT_GT(T_max, 0.05);  // the machine really moves: energy is exchanged
  // Relative to the largest kinetic energy reached; with rtol = 1e-12 the drift is ~1e-10.
  EXPECT_LT(worst / T_max, 1e-8) << "energy drift " << worst << " J, T_max " << T_max << " J";
  RecordProperty("relative_energy_drift", testing::sci(worst / T_max));
}

INSTANTIATE_TEST_SUITE_P(
    RigidBody, EnergyConservation,
    ::testing::Values(EnergyCase{"falling_bdf", 0.5, 0.0, 0.0, 0.0, 0.3, OdeMethod::Bdf},
                      EnergyCase{"falling_adams", 0.5, 0.0, 0.0, 0.0, 0.3, OdeMethod::Adams},
                      EnergyCase{"upward_throw", 0.5, 0.1, 0.6, -0.2, 0.35, OdeMethod::Bdf},
                      EnergyCase{"com_0_3", 0.3, -0.2, 0.4, 0.1, 0.3, OdeMethod::Adams},
                      EnergyCase{"com_0_8", 0.8, 0.2, 0.5, 0.2, 0.4, OdeMethod::Bdf}),
    [](const ::testing::TestParamInfo<EnergyCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace pkmlab
