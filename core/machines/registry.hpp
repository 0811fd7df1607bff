// The machines pkmlab knows: a name, the parameters a configuration gives it, and a factory.
// A new machine of pkmlab is one folder core/machines/<name>/ and one line in registry.cpp (the
// list in docs/ARCHITECTURE.md); a user's is registered at run time (register_machine).
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/machine.hpp"

namespace pkmlab {

struct MachineType {
  std::string name;         // the [machine] type of a configuration file: "prc3"
  std::string description;  // one line, for help and reports
  std::shared_ptr<const ParameterSpecs> (*parameters)();
  // Builds and validates; throws ParameterError naming the parameter.
  MachinePtr (*make)(const ParameterSet& values);
  std::string label;  // how reports name it ("3-PRC"); empty: the name
};

// pkmlab's machines, then those added by register_machine(), in their order.
const std::deque<MachineType>& machine_types();
// Whether `name` may name a registered machine or controller: lower-case letters, digits, '_'.
bool is_registry_name(std::string_view name);

// Adds a machine type (a user's machine, from outside pkmlab): its name (lower-case letters,
// digits, '_'), description, parameter specs and factory. Throws Error for a malformed or
// repeated name or a missing function. Call it before reading configurations or making
// machines; the registry is not meant to change while they are used.
void register_machine(MachineType type);
// Throws Error naming the type and listing the known ones.
const MachineType& machine_type(std::string_view name);
// The machine of `type` with every parameter at its default.
MachinePtr default_machine(std::string_view type);

}  // namespace pkmlab
