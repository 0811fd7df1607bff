#include "core/control.hpp"

#include "core/controllers/context.hpp"
#include "core/errors.hpp"

namespace pkmlab {

Controller::Controller(MachinePtr model, const std::string& name) : model_(std::move(model)) {
  if (!model_) throw Error(name + ": the controller has no model of the machine (null)");
  space_ = &model_->task_space();
}

std::string bound_text(const Bound& b) {
  const std::string hi = ParameterError::format_value(b.hi);
  std::string text =
      b.lo == 0.0 ? (b.lo_open ? "must be positive" : "must be >= 0") +
                        std::string(b.hi_open ? " and less than " : " and at most ") + hi
                  : "must lie in " + std::string(b.lo_open ? "(" : "[") +
                        ParameterError::format_value(b.lo) + ", " + hi + (b.hi_open ? ")" : "]");
  if (!b.reason.empty()) text += " (" + std::string(b.reason) + ")";
  return text;
}

}  // namespace pkmlab
