// Shared by the closed-loop tests: the paper's design values written out, the paper's machine as
// plant and as the controllers' model, comparisons of runs, the sampled-data options, and a
// controller whose forces throw the platform out of its workspace.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/control.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "core/plant.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/support/fixtures.hpp"

namespace pkmlab::testing {

// The paper's design values, written out here rather than taken from IdcGains.
inline constexpr double kOmegaN = 2 * kPi * 3.0;  // rad/s
inline constexpr double kKp = kOmegaN * kOmegaN;  // 355.3 s^-2

inline const prc3::Geometry& geom() { return paper_machine()->geometry(); }

// The simplified model with w = 0.58 and the true masses times `factor` (as a plant or as the
// controllers' model).
inline MachinePtr controller_model(double factor) { return paper_model(factor, 0.58); }

// The true machine: Table 1, legs as uniform rods (the rigid-body plant's prototype).
inline MachinePtr rigid_true() { return paper_machine(); }

inline double max_abs_e(const SimulationResult& r) {
  double m = 0;
  for (const Sample& s : r.samples) m = std::max(m, s.e.cwiseAbs().maxCoeff());
  return m;
}

// max over the common grid of |e_a - e_b| (all components); the grids must be identical.
inline double max_abs_e_diff(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(a.samples.size(), b.samples.size());
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  double m = 0;
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(a.samples[k].t, b.samples[k].t);
    m = std::max(m, (a.samples[k].e - b.samples[k].e).cwiseAbs().maxCoeff());
  }
  return m;
}

inline std::size_t expected_samples(double t0, double t1, double rate) {
  return static_cast<std::size_t>(std::llround((t1 - t0) * rate)) + 1;
}

inline SimulationOptions sampled_options(double rate_hz, double rtol, double atol) {
  SimulationOptions o;
  o.mode = ControlMode::Sampled;
  o.control_rate_hz = rate_hz;
  o.integrator.rtol = rtol;
  o.integrator.atol = atol;
  return o;
}

// Joint forces far beyond the machine's (~25 N): the platform is thrown out of its workspace.
class HugeForceController final : public Controller {
 public:
  HugeForceController() : Controller(controller_model(1.0), "huge_force") {}
  JointVector joint_forces(const ControlInput&, ControllerData&) const override {
    return Vec3(1e6, -1e6, 1e6);
  }
  std::string name() const override { return "huge_force"; }
};

}  // namespace pkmlab::testing
