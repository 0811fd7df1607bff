// pkmlab config --config F [--files]: the configuration as a run reads it: the merged document of
// a composed file (its `extends` chain resolved, experiments/config/toml_compose.cpp), the file's
// own text otherwise; --files lists the chain instead, bases first. Writes nothing.
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {

int run_config(const ConfigOptions& opt, const std::string&) {
  const TomlTable root = TomlTable::load(opt.config);
  if (opt.files) {
    for (const TomlTable::File& f : root.files()) fmt::print("{}\n", f.path);
  } else {
    fmt::print("{}", root.source_text());
  }
  return 0;
}

}  // namespace pkmlab
