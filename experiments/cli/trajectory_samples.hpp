// kinematics --trajectory and inverse-dynamics: a CSV file of a row a sample along the machine's
// trajectory.
#pragma once

#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/io/files.hpp"

namespace pkmlab {

// Writes `out` (atomically: nothing on an Error) with this header, then calls
// row(csv, t, point, state) at t = k / rate_hz, k = 0..n, with the state's kinematics at the
// trajectory's point solved and the joint limits checked there (an Error beyond them).
template <class Row>
void write_trajectory_csv(const std::string& out, const std::vector<std::string>& header,
                          const Machine& machine, const Trajectory& traj, long n, double rate_hz,
                          Row&& row) {
  write_csv(out, header, [&](CsvWriter& csv) {
    const auto s = machine.create_state();
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / rate_hz;
      const TrajectoryPoint pt = traj.sample(t);
      machine.kinematics(pt.p, *s);
      machine.check_joint_limits(*s);
      row(csv, t, pt, *s);
    }
  });
}

}  // namespace pkmlab
