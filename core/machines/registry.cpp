#include "core/machines/registry.hpp"

#include "core/errors.hpp"
#include "core/machines/delta/delta_machine.hpp"
#include "core/machines/prc3/prc3_machine.hpp"

namespace pkmlab {

const std::vector<MachineType>& machine_types() {
  static const std::vector<MachineType> types = {
      {"prc3", "3-PRC translational PKM (Li & Xu 2009)", &prc3::parameter_specs, &prc3::make},
      {"delta", "Delta robot (Autonox RL5-1450, CIIRC)", &delta::parameter_specs, &delta::make},
  };
  return types;
}

const MachineType& machine_type(std::string_view name) {
  std::string known;
  for (const MachineType& t : machine_types()) {
    if (t.name == name) return t;
    known += (known.empty() ? "\"" : ", \"") + t.name + "\"";
  }
  throw Error("unknown machine type \"" + std::string(name) + "\"; known: " + known);
}

MachinePtr default_machine(std::string_view type) {
  const MachineType& t = machine_type(type);
  return t.make(ParameterSet(t.parameters()));
}

}  // namespace pkmlab
