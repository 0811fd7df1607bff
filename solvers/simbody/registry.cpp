// The Simbody models pkmlab knows, one per machine type (solvers/simbody/<name>/).
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "solvers/simbody/delta/simbody_delta.hpp"
#include "solvers/simbody/prc3/simbody_prc3.hpp"
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab {

namespace {

using Factory = std::unique_ptr<SimbodyModel> (*)(const MachinePtr&, const SimbodyModelOptions&);

const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> r = {
      {"prc3", &prc3::make_simbody_model},
      {"delta", &delta::make_simbody_model},
  };
  return r;
}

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
