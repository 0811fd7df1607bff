// Shared by the adaptive-control tests: per machine, the PBRC gains of its Table-2 configuration
// (written out here), the true machine (registry defaults) and the controllers' model (masses x
// factor), and the Lyapunov function of Slotine-Li's law computed from the run's samples.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "core/controllers/adaptive.hpp"
#include "core/machines/registry.hpp"
#include "core/plant.hpp"
#include "solvers/closed_loop.hpp"

namespace pkmlab::testing {

struct Design {
  double K, Lambda;
};
// experiments/configs/table2.toml (3-PRC: the paper's) and delta_table2.toml (the Delta's rule).
inline Design pbrc_design(const std::string& machine) {
  return machine == "delta" ? Design{343.6, 31.42} : Design{150.0, 200.0};
}

// Slotine-Li's parameters on `machine` with its PBRC design's K and Lambda and adaptation gain
// gamma (the rest default: projection on).
inline AdaptiveParams adaptive_params(const std::string& machine, double gamma) {
  AdaptiveParams p;
  p.K = pbrc_design(machine).K;
  p.Lambda = pbrc_design(machine).Lambda;
  p.gamma = gamma;
  return p;
}

inline SimulationOptions exact_options(double t_end) {
  SimulationOptions o;
  o.t_end = t_end;
  o.sensor.exact_state = true;
  o.record_forces = false;
  o.record_states = true;
  o.integrator.rtol = 1e-10;
  o.integrator.atol = 1e-12;
  o.max_steps_per_second = 1e6;
  return o;
}

}  // namespace pkmlab::testing
