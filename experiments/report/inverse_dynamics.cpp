// REPORT.md: the inverse dynamics along the machine's trajectory (pkmlab inverse-dynamics:
// model_validation/forces.csv and its run.json), the joints at the trajectory's start
// (kinematics/trajectory.csv), and whether the joint efforts cross zero, which decides how a
// deviation in percent can be read.
#include <fmt/core.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <numbers>
#include <string>

#include "core/machines/registry.hpp"
#include "experiments/io/csv_read.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

// An effort that changes sign with less than this share of its range on one side crosses zero
// "barely".
constexpr double kBarely = 0.1;

// The joints at the start of the trajectory, from kinematics/trajectory.csv (pkmlab kinematics
// --trajectory): "| q at p = (..), the start of <trajectory> (<unit>[; deg]) | ... |".
void start_row(std::ostream& md, const MachineResults& m) {
  const fs::path csv = m.root / "kinematics" / "trajectory.csv";
  if (!fs::exists(csv)) return;
  const MachinePtr machine = default_machine(m.type);
  const auto& joints = machine->joints();
  CsvReadOptions o;
  o.require_columns = {"t", "px", "py", "pz"};
  for (const JointInfo& j : joints) o.require_columns.push_back(j.name);
  const CsvTable k = read_csv(csv.string(), o);
  if (k.rows() == 0 || *k.at(0, "t") != 0.0) return;
  const std::string unit = joints.front().unit;
  md << fmt::format("| q at p = ({:.4g}, {:.4g}, {:.4g}), the start of {} ({}{}) | ",
                    *k.at(0, "px"), *k.at(0, "py"), *k.at(0, "pz"), trajectory_label(m), unit,
                    unit == "rad" ? "; deg" : "");
  for (std::size_t i = 0; i < joints.size(); ++i)
    md << fmt::format("{}{:.6f}", i == 0 ? "" : ", ", *k.at(0, joints[i].name));
  if (unit == "rad")
    md << fmt::format("; {:.4f} deg", *k.at(0, joints[0].name) * 180.0 / std::numbers::pi);
  md << " |\n";
}

}  // namespace

void inverse_dynamics(std::ostream& md, const MachineResults& m) {
  const auto run = read_json(m.root / "model_validation" / "forces.csv.run.json");
  if (!run) return;
  const auto& r = *run;
  const Effort e = joint_effort(m);
  const std::string traj = trajectory_label(m);
  md << fmt::format("### Inverse dynamics along {} (prototype and simplified model)\n\n", traj);
  md << fmt::format(
      "`{}` wrote `{}model_validation/forces.csv`: the joint {}s ({}) of the rigid-body "
      "prototype and of the simplified model at w = {}{}, at {} Hz for t in [0, {}] s.\n\n",
      r.at("command").get<std::string>(), m.link, e.word, e.unit, num(r, "mass_factor_w"),
      r.contains("ml_reading")
          ? fmt::format(" (M_l reading: {})", r.at("ml_reading").get<std::string>())
          : std::string(),
      num(r, "rate_hz"), default_machine(m.type)->default_trajectory()->duration());
  const MachinePtr machine = default_machine(m.type);
  const TaskVector home = machine->task_space().to_file(machine->home());
  std::string at_home =
      fmt::format("at home p = ({:.4g}, {:.4g}, {:.4g})", home(0), home(1), home(2));
  if (machine->task_space().has_orientation())
    at_home += fmt::format(", angles = ({:.4g}, {:.4g}, {:.4g}) deg", home(3), home(4), home(5));
  md << "| quantity | value |\n|---|---|\n";
  start_row(md, m);
  md << fmt::format("| static {} {}, prototype ({}) | {:.4f} |\n", e.word, at_home, e.unit,
                    num(r, "static_force_home_prototype_N"));
  md << fmt::format("| static {} {}, simplified model at w = {} ({}) | {:.4f} |\n", e.word, at_home,
                    num(r, "mass_factor_w"), e.unit, num(r, "static_force_home_model_N"));
  const auto& lo = r.at("prototype_force_min_N");
  const auto& hi = r.at("prototype_force_max_N");
  for (int i = 0; i < static_cast<int>(lo.size()); ++i)
    md << fmt::format("| prototype {}{} range along {} ({}) | [{:.3f}, {:.3f}] |\n", e.symbol,
                      i + 1, traj, e.unit, lo.at(i).get<double>(), hi.at(i).get<double>());
  // Which efforts change sign along the trajectory, and by how much (the smaller sign's share of
  // the range; "barely" below kBarely): a deviation in percent of the instantaneous effort is
  // meaningless where it crosses zero.
  std::string crossing, shares;
  for (int i = 0; i < static_cast<int>(lo.size()); ++i) {
    const double a = lo.at(i).get<double>(), b = hi.at(i).get<double>();
    if (!(a < 0.0 && b > 0.0)) continue;
    const double share = std::min(-a, b) / (b - a);
    crossing += fmt::format("{}leg {} {}", crossing.empty() ? "" : ", ", i + 1,
                            share < kBarely ? "barely" : "widely");
    shares += fmt::format("{}{:.0f} %", shares.empty() ? "" : ", ", 100.0 * share);
  }
  if (crossing.empty())
    md << fmt::format(
        "| model deviation 100 ({0}_model - {0}_prototype) / {0}_prototype (%) | "
        "[{1:.3f}, {2:.3f}] |\n\n",
        e.symbol, num(r, "deviation_percent_min"), num(r, "deviation_percent_max"));
  else
    md << fmt::format(
        "\nThe {}s cross zero along {} ({}; the smaller sign's share of the range: {}), so a "
        "deviation in percent of the instantaneous {} is meaningless there; the model validation "
        "below divides by each leg's peak |{}| instead (`[validation] deviation_scale = "
        "\"leg_peak\"`).\n\n",
        e.word, traj, crossing, shares, e.word, e.symbol);
  // The paper's own readings (its Fig. 4 and Section 3.3), when the results are set beside it.
  const auto paper = paper_reference(m);
  const auto w = read_json(m.root / "optimisation" / "w.json");
  const MassDistributionInfo mass = default_machine(m.type)->mass_distribution();
  const bool explained = mass.single_link && w && w->contains("prototype") &&
                         w->contains("criteria") && w->at("prototype").contains(mass.key);
  if (!paper && !explained) return;
  if (paper)
    md << fmt::format(
        "The paper reads {} {} at home in its Fig. 4 and finds deviations within {} % at w = {} "
        "against ADAMS",
        num(*paper, "fig4_static_force_home_N"), e.unit,
        num(paper->at("validation"), "deviation_within_percent"),
        num(paper->at("validation"), "w"));
  if (explained) {
    const double c = num(w->at("prototype"), mass.key.c_str());
    md << fmt::format(
        "{} distal links whose centre of mass is at c = {} of their length, statics splits "
        "each link's weight between its ends in proportion to where its centre of mass lies, so "
        "the lumped gravity term is exact at w = c = {}, and our prototype's own best w (below) "
        "is w* = {:.4f} for the largest deviation",
        paper ? "; with" : "With", c, c, w->at("criteria").at("minimax").at("w").get<double>());
  }
  md << " (MODEL.md, section 3).\n\n";
}

}  // namespace pkmlab::report
