// pkmlab inverse-dynamics: actuator forces along Eq. 21 for the prototype and the simplified model.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/cli/trajectory_samples.hpp"
#include "experiments/config/limits.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

int run_inverse_dynamics(const InverseDynamicsOptions& opt, const std::string& command_line) {
  MachineConfig cfg = load_machine_config(opt.config);
  if (opt.w) {
    try {
      cfg.machine = cfg.machine->with_parameter("model.mass_factor_w", *opt.w);
    } catch (const ParameterError& e) {
      throw Error(fmt::format("--w {}: {}", *opt.w, e.what()));
    }
  }
  const Machine& machine = *cfg.machine;
  const ParameterSet& params = machine.parameters();
  const auto traj = machine.default_trajectory();
  const long n = limits::sample_count("--rate", traj->duration(), opt.rate_hz, 7) - 1;
  const std::string out = default_output(opt.out, cfg.type, InverseDynamicsOptions::kDefaultLeaf);
  OutputSession session = OutputSession::single_file(out, "inverse-dynamics", command_line);

  const int nq = machine.nq();
  double dev_min = INFINITY, dev_max = -INFINITY;  // 100 (f_model - f_prototype) / f_prototype
  JointVector f_min = JointVector::Constant(nq, INFINITY);
  JointVector f_max = JointVector::Constant(nq, -INFINITY);
  std::vector<std::string> header = {"t"};
  for (const char* which : {"_prototype", "_model"})
    for (int i = 1; i <= nq; ++i) header.push_back(fmt::format("f{}{}", i, which));
  std::vector<double> row;
  write_trajectory_csv(
      out, header, machine, *traj, n, opt.rate_hz,
      [&](CsvWriter& csv, double t, const TrajectoryPoint& pt, const KinematicState& s) {
        const JointVector fp = machine.prototype_inverse_dynamics(s, pt.v, pt.a);
        const JointVector fm = machine.simplified_inverse_dynamics(s, pt.v, pt.a);
        f_min = f_min.cwiseMin(fp);
        f_max = f_max.cwiseMax(fp);
        const JointVector dev = 100.0 * (fm - fp).cwiseQuotient(fp);
        dev_min = std::min(dev_min, dev.minCoeff());
        dev_max = std::max(dev_max, dev.maxCoeff());
        row.assign(1, t);
        row.insert(row.end(), fp.data(), fp.data() + nq);
        row.insert(row.end(), fm.data(), fm.data() + nq);
        csv.row(row);
      });
  const auto s = machine.create_state();
  machine.kinematics(machine.home(), *s);
  const TaskVector rest = TaskVector::Zero(machine.nv());
  const JointVector static_p = machine.prototype_inverse_dynamics(*s, rest, rest);
  const JointVector static_m = machine.simplified_inverse_dynamics(*s, rest, rest);
  const auto list = [](const JointVector& v) { return std::vector<double>(v.begin(), v.end()); };

  const RunInfo info = run_info(command_line, opt.config, TomlTable::load(opt.config));
  nlohmann::json extra = {{"output", out}, {"mass_factor_w", params["model.mass_factor_w"]}};
  if (params.contains("model.ml_reading")) extra["ml_reading"] = params.choice("model.ml_reading");
  extra.update(nlohmann::json{{"rate_hz", opt.rate_hz},
                              {"prototype_force_min_N", list(f_min)},
                              {"prototype_force_max_N", list(f_max)},
                              {"static_force_home_prototype_N", static_p(0)},
                              {"static_force_home_model_N", static_m(0)},
                              {"deviation_percent_min", dev_min},
                              {"deviation_percent_max", dev_max}});
  write_run_info_file(single_file_run_info_path(out), info, extra);
  session.commit();
  // The joints' own unit: forces in N on the 3-PRC's slides, torques in N m on the Delta's
  // rotors.
  std::string unit;
  for (const JointInfo& j : machine.joints())
    if (unit.find(j.force_unit) == std::string::npos)
      unit += (unit.empty() ? "" : "/") + j.force_unit;
  const std::string what = unit == "N" ? "forces" : unit == "N m" ? "torques" : "efforts";
  fmt::print("wrote {} ({} rows, w = {}); prototype {} in [{:.3f}, {:.3f}] {}\n", out, n + 1,
             params["model.mass_factor_w"], what, f_min.minCoeff(), f_max.maxCoeff(), unit);
  return 0;
}

}  // namespace pkmlab
