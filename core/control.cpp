#include "core/control.hpp"

#include "core/errors.hpp"

namespace pkmlab {

Controller::Controller(MachinePtr model, const std::string& name) : model_(std::move(model)) {
  if (!model_) throw Error(name + ": the controller has no model of the machine (null)");
}

}  // namespace pkmlab
