// The cross-check of a machine's two virtual prototypes, our rigid-body model against its Simbody
// model (solvers/simbody/crosscheck.hpp), written under a folder: forces.csv, forward.csv,
// energy.csv, crosscheck.json, two figures (PNG + PDF) and run.json.
#pragma once

#include <string>

#include "core/machine.hpp"
#include "experiments/io/files.hpp"

namespace pkmlab {

struct CrosscheckSummary {
  std::string path_label;                            // the trajectory's ("Eq. 21")
  double max_rel_diff = 0, max_rel_diff_solved = 0;  // forces along the path
  double static_rigid_N = 0, static_simbody_N = 0;   // joint 1 at home
  double forward_duration_s = 0;
  double same_integrator_position_m = 0, own_integrator_position_m = 0;
  double energy_relative_drift = 0;  // of T_max, Simbody's own integrator, f = 0
  bool has_orientation = false;      // the platform turns: the rotations below are reported
  double same_integrator_rotation_rad = 0, own_integrator_rotation_rad = 0;
};

// rate_hz: samples along the trajectory and of the forward runs; forward_duration_s: the
// open-loop run. Throws Error when the machine has no Simbody model.
CrosscheckSummary run_crosscheck_study(const MachinePtr& machine, double rate_hz,
                                       double forward_duration_s, const std::string& out_dir,
                                       const RunInfo& info);

}  // namespace pkmlab
