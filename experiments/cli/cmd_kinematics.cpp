// pkmlab kinematics: inverse or forward kinematics of a point, or IK along Eq. 21.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/cli/trajectory_samples.hpp"
#include "experiments/config/limits.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace {

Vec3 vec3_of(const std::vector<double>& v, const char* option) {
  if (v.size() != 3) throw Error(fmt::format("{} takes three numbers, got {}", option, v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw Error(fmt::format("{}: {} is not a finite number", option, x));
  return Vec3(v[0], v[1], v[2]);
}

void print_state(const Machine& machine, const KinematicState& s) {
  const SingularityMeasures m = machine.singularity_measures(s);
  fmt::print("p (m)      = [{:.12g}, {:.12g}, {:.12g}]\n", s.p.x(), s.p.y(), s.p.z());
  fmt::print("q ({})      = [{:.12g}, {:.12g}, {:.12g}]\n", machine.joints()[0].unit, s.q(0),
             s.q(1), s.q(2));
  for (int i = 0; i < 3; ++i)
    fmt::print("J row {}    = [{:.9g}, {:.9g}, {:.9g}]\n", i + 1, s.J(i, 0), s.J(i, 1), s.J(i, 2));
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
    machine.kinematics(vec3_of(opt.point, "--point"), *s);
    print_state(machine, *s);
    machine.check_joint_limits(*s);  // after printing: the user sees where the point lies
    return 0;
  }
  if (!opt.joints.empty()) {
    const Vec3 q = vec3_of(opt.joints, "--joints");
    const Vec3 guess = opt.guess.empty() ? Vec3(machine.home()) : vec3_of(opt.guess, "--guess");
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
  std::vector<std::string> header = {"t", "px", "py", "pz"};
  for (const JointInfo& j : machine.joints()) header.push_back(j.name);
  for (const JointInfo& j : machine.joints()) header.push_back(j.name + "_dot");
  header.insert(header.end(), {"min_abs_lambda", "cond_J"});
  write_trajectory_csv(
      out, header, machine, *traj, n, opt.rate_hz,
      [&](CsvWriter& csv, double t, const TrajectoryPoint& pt, const KinematicState& s) {
        const Vec3 qd = mul(s.J, pt.v);
        const SingularityMeasures m = machine.singularity_measures(s);
        csv.row({t, pt.p.x(), pt.p.y(), pt.p.z(), s.q(0), s.q(1), s.q(2), qd(0), qd(1), qd(2),
                 m.min_abs_lambda, m.cond_j});
      });
  const RunInfo info = run_info(command_line, opt.config, TomlTable::load(opt.config));
  write_run_info_file(single_file_run_info_path(out), info,
                      {{"output", out}, {"rate_hz", opt.rate_hz}});
  session.commit();
  fmt::print("wrote {} ({} rows)\n", out, n + 1);
  return 0;
}

}  // namespace pkmlab
