// pkmlab crosscheck: our rigid-body prototype against the Simbody multibody model of the same
// machine (experiments/studies/crosscheck.hpp): forces along the machine's trajectory, static
// forces at home, open-loop forward dynamics from the same state with the same forces, energy.
#include <fmt/core.h>

#include <cmath>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/studies/crosscheck.hpp"

namespace pkmlab {

int run_crosscheck(const CrosscheckOptions& opt, const std::string& command_line) {
  if (!(opt.rate_hz > 0.0) || !std::isfinite(opt.rate_hz) || opt.rate_hz > 1e5)
    throw Error(fmt::format("--rate {}: must be a positive number of samples per second (<= 1e5)",
                            opt.rate_hz));
  if (!(opt.forward_duration_s > 0.0) || !(opt.forward_duration_s <= 10.0))
    throw Error(fmt::format("--duration {}: must lie in (0, 10] s", opt.forward_duration_s));
  const MachineConfig cfg = load_machine_config(opt.config);
  const RunInfo info = run_info(command_line, opt.config, TomlTable::load(opt.config));
  const std::string out = default_output(opt.out_dir, cfg.type, CrosscheckOptions::kDefaultLeaf);
  OutputSession session(out, "crosscheck", command_line);
  const CrosscheckSummary s =
      run_crosscheck_study(cfg.machine, opt.rate_hz, opt.forward_duration_s, out, info);
  session.commit();
  fmt::print(
      "forces along {}: max relative difference {:.2e} (prescribed motion), {:.2e} (solved); "
      "static at home: rigid {:.4f} N, simbody {:.4f} N\n",
      s.path_label, s.max_rel_diff, s.max_rel_diff_solved, s.static_rigid_N, s.static_simbody_N);
  fmt::print(
      "forward dynamics over {} s: max |dx| {:.2e} m on the same integrator (CVODE), {:.2e} m "
      "on Simbody's own; energy drift (f = 0) {:.2e} of T_max\n",
      s.forward_duration_s, s.same_integrator_position_m, s.own_integrator_position_m,
      s.energy_relative_drift);
  if (s.has_orientation)
    fmt::print(
        "forward dynamics, the platform's rotation: max angle {:.2e} rad on the same integrator, "
        "{:.2e} rad on Simbody's own\n",
        s.same_integrator_rotation_rad, s.own_integrator_rotation_rad);
  fmt::print(
      "wrote {}/ (forces.csv, forward.csv, energy.csv, crosscheck.json, run.json, "
      "forces_difference.png/.pdf, forward_difference.png/.pdf)\n",
      out);
  return 0;
}

}  // namespace pkmlab
