// The controllers pkmlab knows, and a controller section of a configuration read into its typed
// parameters.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "experiments/config/controller_registry.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {

// A controller section read into its typed parameters (core/controllers/<name>.hpp: the
// parameter struct and its visit()): type = one of controller_types() (pkmlab's and the
// registered ones: controller_registry.hpp). Numeric
// parameters can be read and set by their keys (the gain optimisation, the robust design), and
// the controller is built from the struct: nothing re-serialises a section.
class ControllerSpec {
 public:
  ControllerSpec(const ControllerType* ops, std::shared_ptr<void> params, std::string section);

  const std::string& type() const;
  const std::string& section() const { return section_; }  // "controllers.idc", for messages
  // The numeric keys of the type's parameters, in its order.
  std::vector<std::string> numeric_keys() const;
  bool has_key(std::string_view key) const;
  // The value of a numeric key; nullopt for an optional key left unset (the controller then
  // derives it: effective()). Throws Error for a key the type does not have.
  std::optional<double> get(std::string_view key) const;
  // Sets a numeric key. Throws ParameterError (field "<section>.<key>") for a value out of the
  // key's bounds, Error for a key the type does not have.
  void set(std::string_view key, double value);
  // The value a controller built from this spec uses for `key` (its derived optional values).
  std::optional<double> effective(const Controller& built, std::string_view key) const;
  // Builds the controller. Throws ParameterError (from the controller's validation).
  std::unique_ptr<Controller> build(const ControllerContext& ctx) const;

 private:
  const ControllerType* ops_;
  std::shared_ptr<void> params_;
  std::string section_;
};

// Reads a controller section: `type` picks the controller, the other keys are its parameters
// (`label` is left to the caller). Every key is validated; finish() of the document reports
// misspelt ones.
ControllerSpec read_controller(const TomlTable& section);
// Builds a controller from a spec, reporting a ParameterError as a ConfigError at the section's
// key it names.
std::unique_ptr<Controller> build_controller(const TomlTable& section, const ControllerSpec& spec,
                                             const ControllerContext& ctx);
// read_controller then build_controller.
std::unique_ptr<Controller> make_controller(const TomlTable& section, const ControllerContext& ctx);

}  // namespace pkmlab
