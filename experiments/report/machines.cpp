// REPORT.md: the machine as `pkmlab draw` drew it (<machine>/draw/run.json): its picture at home
// beside its parameters, its animation along its trajectory linked.
// Every value is read from run.json.
#include <fmt/core.h>

#include <filesystem>
#include <string>

#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

std::string value_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  return fmt::format("{:.6g}", v.get<double>());
}

// A markdown table cell: no '|' and no line break.
std::string cell(std::string s) {
  for (char& c : s)
    if (c == '|' || c == '\n') c = ' ';
  return s;
}

void machine(std::ostream& md, const std::string& link, const nlohmann::json& r) {
  const auto& figures = r.at("figures");
  const auto& p = r.at("point_m");
  const auto& q = r.at("joints");
  md << fmt::format("#### {} (`{}`)\n\n", r.at("description").get<std::string>(),
                    r.at("machine").get<std::string>());
  std::string joints;
  for (const auto& x : q)
    joints += fmt::format("{}{:.5g}", joints.empty() ? "" : ", ", x.get<double>());
  md << fmt::format(
      "`{}`: the machine at {} p = ({:.4g}, {:.4g}, {:.4g}) m, joints q = ({}) {}.\n\n",
      r.at("command").get<std::string>(), r.at("pose").get<std::string>(), p.at(0).get<double>(),
      p.at(1).get<double>(), p.at(2).get<double>(), joints, r.at("joint_unit").get<std::string>());
  const std::string still = figures.at(0).get<std::string>();
  md << fmt::format(
      "<table><tr><td valign=\"top\"><img src=\"{0}{1}.png\" width=\"440\" alt=\"{1}\"><br>"
      "<a href=\"{0}{1}.pdf\">{1}.pdf</a></td><td valign=\"top\">\n\n",
      link, still);
  md << "| parameter | value | unit | what |\n|---|---|---|---|\n";
  for (const auto& par : r.at("parameters"))
    md << fmt::format("| `{}` | {} | {} | {} |\n", par.at("name").get<std::string>(),
                      value_text(par.at("value")), cell(par.at("unit").get<std::string>()),
                      cell(par.at("description").get<std::string>()));
  md << "\n</td></tr></table>\n\n";
  if (r.contains("trajectory") && figures.size() > 1) {
    const auto& t = r.at("trajectory");
    md << fmt::format("Along its trajectory ({}, {} s): [{}.gif]({}{}.gif), {} frames.\n\n",
                      t.at("label").get<std::string>(), t.at("duration_s").get<double>(),
                      figures.at(1).get<std::string>(), link, figures.at(1).get<std::string>(),
                      t.at("frames").get<int>());
  }
}

}  // namespace

void machine_drawing(std::ostream& md, const MachineResults& m) {
  const auto run = read_json(m.root / "draw" / "run.json");
  if (!run) return;
  md << "### The machine\n\n"
        "The machine drawn by `pkmlab draw` in 3-D (gravity down the picture, equal scales): "
        "its fixed base, the actuators' guides (rails or motor axes), the actuated links "
        "(sliders or upper arms), the distal links (legs or forearms), the platform and, "
        "dashed in pink, the desired path of the platform centre; beside it the parameters the "
        "machine was built from.\n\n";
  machine(md, m.link + "draw/", *run);
}

}  // namespace pkmlab::report
