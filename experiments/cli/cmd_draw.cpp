// pkmlab draw: pictures of the machine of a configuration (experiments/studies/draw.hpp).
#include <fmt/core.h>

#include <cmath>

#include "experiments/cli/commands.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/studies/draw.hpp"

namespace pkmlab {

int run_draw(const DrawOptions& opt, const std::string& command_line) {
  DrawRequest r;
  r.machine = load_machine_config(opt.config);
  r.config_file = opt.config;
  const RunInfo provenance = run_info({}, opt.config, TomlTable::load(opt.config));
  r.config_text = provenance.config_text;
  r.config_files = provenance.config_files;
  if (!opt.point.empty()) {
    if (opt.point.size() != 3)
      throw Error(fmt::format("--point takes three numbers, got {}", opt.point.size()));
    for (double x : opt.point)
      if (!std::isfinite(x)) throw Error(fmt::format("--point: {} is not a finite number", x));
    r.point = Vec3(opt.point[0], opt.point[1], opt.point[2]);
  }
  r.trajectory = opt.trajectory;
  r.out_dir = default_output(opt.out_dir, r.machine.type, DrawOptions::kDefaultLeaf);
  const std::vector<std::string> files = draw_machine(r, command_line);
  fmt::print("wrote");
  for (const std::string& f : files) fmt::print(" {}", f);
  fmt::print("\n");
  return 0;
}

}  // namespace pkmlab
