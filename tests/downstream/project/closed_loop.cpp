// The paper's IDC on the 3-PRC under a 20 % mass error along Eq. 21, through pkmlab's installed
// headers: on our rigid-body prototype and on the Simbody model (Simbody and the static CVODE in
// one process). Two engines, one machine: their e_max must agree within 1 %.
#include <cmath>
#include <cstdio>

#include "core/controllers/idc.hpp"
#include "core/machines/registry.hpp"
#include "core/plant.hpp"
#include "solvers/simbody/simbody_plant.hpp"
#include "solvers/tracking.hpp"

int main() {
  using namespace pkmlab;
  const MachinePtr truth = default_machine("prc3");
  const InverseDynamicsController idc(truth->with_masses_scaled(0.8));  // 3 Hz, zeta = 1
  const auto trajectory = truth->default_trajectory();
  const RigidBodyPlant rigid(truth);
  const SimbodyPlant simbody(truth);
  ClosedLoopSimulator sim;
  double e_max[2] = {0, 0};
  const Plant* plants[] = {&rigid, &simbody};
  for (int k = 0; k < 2; ++k) {
    const TrackingOutcome o = run_tracking(sim, *plants[k], idc, *trajectory, {}, 2.0);
    if (!o.ok()) {
      std::fprintf(stderr, "%s plant: %s\n", plants[k]->name().c_str(),
                   o.failure_message().c_str());
      return 1;
    }
    e_max[k] = o.metrics->e_max;
    std::printf("IDC on the %s plant: e_max = %.6f mm\n", plants[k]->name().c_str(),
                1e3 * e_max[k]);
  }
  const double rel = std::abs(e_max[1] - e_max[0]) / e_max[0];
  std::printf("relative difference of e_max: %.3e\n", rel);
  return rel < 1e-2 ? 0 : 2;
}
