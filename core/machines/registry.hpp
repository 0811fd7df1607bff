// The machines pkmlab knows: a name, the parameters a configuration gives it, and a factory.
// A new machine is one folder core/machines/<name>/ and one line in registry.cpp.
#pragma once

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
};

const std::vector<MachineType>& machine_types();
// Throws Error naming the type and listing the known ones.
const MachineType& machine_type(std::string_view name);
// The machine of `type` with every parameter at its default.
MachinePtr default_machine(std::string_view type);

}  // namespace pkmlab
