// pkmlab draw: pictures of the machine of a configuration (experiments/studies/draw.hpp).
#include <fmt/core.h>

#include <cmath>

#include "experiments/cli/commands.hpp"
#include "experiments/cli/option_numbers.hpp"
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
  if (!opt.point.empty()) r.point = Vec3(option_numbers(opt.point, 3, "--point"));
  r.trajectory = opt.trajectory;
  r.out_dir = default_output(opt.out_dir, r.machine.type, DrawOptions::kDefaultLeaf);
  const std::vector<std::string> files = draw_machine(r, command_line);
  fmt::print("wrote");
  for (const std::string& f : files) fmt::print(" {}", f);
  fmt::print("\n");
  return 0;
}

}  // namespace pkmlab
