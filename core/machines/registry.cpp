#include "core/machines/registry.hpp"

#include <algorithm>
#include <utility>

#include "core/errors.hpp"
#include "core/machines/delta/delta_machine.hpp"
#include "core/machines/hexapod/hexapod_machine.hpp"
#include "core/machines/prc3/prc3_machine.hpp"

namespace pkmlab {

namespace {

// A deque: machine_type() hands out references that an addition must not move.
std::deque<MachineType>& registry() {
  static std::deque<MachineType> types = {
      {"prc3", "3-PRC translational PKM (Li & Xu 2009)", &prc3::parameter_specs, &prc3::make,
       "3-PRC"},
      {"delta", "Delta robot (Autonox RL5-1450, CIIRC)", &delta::parameter_specs, &delta::make,
       "Delta"},
      {"hexapod", "Gough-Stewart platform (Harib & Srinivasan 2003)", &hexapod::parameter_specs,
       &hexapod::make, "Hexapod"},
  };
  return types;
}

}  // namespace

const std::deque<MachineType>& machine_types() { return registry(); }

bool is_registry_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

void register_machine(MachineType type) {
  if (!is_registry_name(type.name))
    throw Error("register_machine: the type name '" + type.name +
                "' must be lower-case letters, digits and '_'");
  if (!type.parameters || !type.make)
    throw Error("register_machine: '" + type.name + "' lacks its parameter specs or factory");
  for (const MachineType& t : registry())
    if (t.name == type.name)
      throw Error("register_machine: a machine '" + type.name + "' is already registered");
  if (type.label.empty()) type.label = type.name;
  registry().push_back(std::move(type));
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
