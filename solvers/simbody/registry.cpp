// The Simbody models pkmlab knows, one per machine type: each folder solvers/simbody/<name>/
// registers its own (its CMakeLists.txt; the list is generated into registry_list.inc).
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_model.hpp"
// The generated list (solvers/simbody/CMakeLists.txt):
#include "registry_list.inc"

namespace pkmlab {

namespace {

const auto& registry() { return simbody_registry::models(); }

}  // namespace

bool has_simbody_model(const std::string& type) {
  for (const auto& [name, f] : registry())
    if (name == type) return true;
  return false;
}

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  if (!machine) throw Error("Simbody model: no machine (null)");
  for (const auto& [name, f] : registry())
    if (name == machine->type()) return f(machine, options);
  throw Error("no Simbody model for machine type '" + machine->type() + "'");
}

}  // namespace pkmlab
