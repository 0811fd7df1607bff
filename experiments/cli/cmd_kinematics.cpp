// pkmlab kinematics: inverse or forward kinematics of a point, or IK along Eq. 21.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/cli/option_numbers.hpp"
#include "experiments/cli/trajectory_samples.hpp"
#include "experiments/config/limits.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace {

// A pose as files give it: x, y, z (m), and roll, pitch, yaw (deg) on a machine with orientation.
TaskPose pose_of(const Machine& machine, const std::vector<double>& v, const char* option) {
  return machine.task_space().from_file(option_numbers(v, machine.nv(), option));
}

// The pose's file coordinates as the CSV's first columns: px, py, pz (m), then roll_deg,
// pitch_deg, yaw_deg.
std::vector<std::string> pose_columns(const Machine& machine) {
  std::vector<std::string> h;
  for (const TaskCoordinate& c : machine.task_space().coordinates()) {
    std::string name = c.unit == "m" ? "p" : "";
    name.append(c.name);
    if (c.unit != "m") name.append("_").append(c.unit);
    h.push_back(name);
  }
  return h;
}

void print_state(const Machine& machine, const KinematicState& s) {
  const SingularityMeasures m = machine.singularity_measures(s);
  const TaskVector c = machine.task_space().to_file(s.p);
  fmt::print("p (m)      = [{:.12g}, {:.12g}, {:.12g}]\n", c(0), c(1), c(2));
  if (machine.task_space().has_orientation())
    fmt::print("angles (deg) = [{:.12g}, {:.12g}, {:.12g}] (roll, pitch, yaw)\n", c(3), c(4), c(5));
  const auto list = [](const auto& v, const char* spec) {
    std::string out;
    for (Eigen::Index i = 0; i < v.size(); ++i)
      out += fmt::format(fmt::runtime(i == 0 ? std::string(spec) : ", " + std::string(spec)), v(i));
    return out;
  };
  fmt::print("q ({})      = [{}]\n", machine.joints()[0].unit, list(s.q, "{:.12g}"));
  for (Eigen::Index i = 0; i < s.J.rows(); ++i)
    fmt::print("J row {}    = [{}]\n", i + 1, list(s.J.row(i), "{:.9g}"));
  fmt::print("min |lambda_i| = {:.6g}, det J_x = {:.6g}, cond J = {:.6g}\n", m.min_abs_lambda,
             m.det_jx, m.cond_j);
}

}  // namespace

int run_kinematics(const KinematicsOptions& opt, const std::string& command_line) {
  const MachineConfig cfg = load_machine_config(opt.config);
  const Machine& machine = *cfg.machine;
  const int modes = (!opt.point.empty()) + (!opt.joints.empty()) + (opt.trajectory ? 1 : 0);
  if (modes != 1) throw Error("kinematics: give exactly one of --point, --joints, --trajectory");

  if (!opt.point.empty()) {
    const auto s = machine.create_state();
    machine.kinematics(pose_of(machine, opt.point, "--point"), *s);
    print_state(machine, *s);
    machine.check_joint_limits(*s);  // after printing: the user sees where the point lies
    return 0;
  }
  if (!opt.joints.empty()) {
    const JointVector q = option_numbers(opt.joints, machine.nq(), "--joints");
    const TaskPose guess =
        opt.guess.empty() ? machine.home() : pose_of(machine, opt.guess, "--guess");
    const FkResult r = machine.forward_kinematics(q, guess);
    const auto s = machine.create_state();
    machine.kinematics(r.p, *s);
    fmt::print("forward kinematics converged in {} Newton iterations\n", r.iterations);
    print_state(machine, *s);
    return 0;
  }
  const auto traj = machine.default_trajectory();
  const long n = limits::sample_count("--rate", traj->duration(), opt.rate_hz, 12) - 1;
  const std::string out = default_output(opt.out, cfg.type, KinematicsOptions::kDefaultLeaf);
  OutputSession session = OutputSession::single_file(out, "kinematics", command_line);
  std::vector<std::string> header = {"t"};
  for (const std::string& c : pose_columns(machine)) header.push_back(c);
  for (const JointInfo& j : machine.joints()) header.push_back(j.name);
  for (const JointInfo& j : machine.joints()) header.push_back(j.name + "_dot");
  header.insert(header.end(), {"min_abs_lambda", "cond_J"});
  std::vector<double> row;
  write_trajectory_csv(
      out, header, machine, *traj, n, opt.rate_hz,
      [&](CsvWriter& csv, double t, const TrajectoryPoint& pt, const KinematicState& s) {
        const JointVector qd = mul(s.J, pt.v);
        const SingularityMeasures m = machine.singularity_measures(s);
        const TaskVector c = machine.task_space().to_file(pt.p);
        row.assign(1, t);
        row.insert(row.end(), c.data(), c.data() + c.size());
        row.insert(row.end(), s.q.data(), s.q.data() + s.q.size());
        row.insert(row.end(), qd.data(), qd.data() + qd.size());
        row.insert(row.end(), {m.min_abs_lambda, m.cond_j});
        csv.row(row);
      });
  const RunInfo info = run_info(command_line, opt.config, TomlTable::load(opt.config));
  write_run_info_file(single_file_run_info_path(out), info,
                      {{"output", out}, {"rate_hz", opt.rate_hz}});
  session.commit();
  fmt::print("wrote {} ({} rows)\n", out, n + 1);
  return 0;
}

}  // namespace pkmlab
