#include "experiments/config/controllers.hpp"

#include <deque>
#include <mutex>
#include <utility>

#include "core/controllers/adaptive.hpp"
#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "core/machines/registry.hpp"

namespace pkmlab {

namespace {

using controller_fields::KeyVisitor;

// The controllers pkmlab knows, then those registered at run time (register_controller). A
// deque: a ControllerSpec keeps a pointer to its entry, which an addition must not move.
struct Registry {
  std::mutex mutex;
  std::deque<ControllerType> types{
      controller_type<InverseDynamicsController>("idc"),
      controller_type<RobustInverseDynamicsController>("ridc"),
      controller_type<PassivityBasedRobustController>("pbrc"),
      controller_type<PdGravityController>("pd_gravity"),
      controller_type<AdaptiveController>("adaptive"),
  };
};

Registry& registry() {
  static Registry r;
  return r;
}

const ControllerType* find_type(const std::string& type) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  for (const ControllerType& o : r.types)
    if (o.type == type) return &o;
  return nullptr;
}

}  // namespace

void register_controller(ControllerType type) {
  if (!is_registry_name(type.type))
    throw Error("register_controller: the type name '" + type.type +
                "' must be lower-case letters, digits and '_'");
  if (!type.read || !type.keys || !type.build || !type.effective || !type.copy)
    throw Error("register_controller: '" + type.type +
                "' lacks a function (use controller_type<C>(name))");
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);  // the check and the addition under one lock
  for (const ControllerType& o : r.types)
    if (o.type == type.type)
      throw Error("register_controller: a controller '" + type.type + "' is already registered");
  r.types.push_back(std::move(type));
}

ControllerSpec::ControllerSpec(const ControllerType* ops, std::shared_ptr<void> params,
                               std::string section)
    : ops_(ops), params_(std::move(params)), section_(std::move(section)) {}

const std::string& ControllerSpec::type() const { return ops_->type; }

std::vector<std::string> ControllerSpec::numeric_keys() const {
  KeyVisitor v{KeyVisitor::Mode::List, {}, 0.0, &section_, {}, false, std::nullopt};
  ops_->keys(params_.get(), v);
  return v.keys;
}

bool ControllerSpec::has_key(std::string_view key) const {
  for (const std::string& k : numeric_keys())
    if (k == key) return true;
  return false;
}

std::optional<double> ControllerSpec::get(std::string_view key) const {
  KeyVisitor v{KeyVisitor::Mode::Get, key, 0.0, &section_, {}, false, std::nullopt};
  ops_->keys(params_.get(), v);
  if (!v.found)
    throw Error(section_ + ": the '" + type() + "' controller has no parameter '" +
                std::string(key) + "'");
  return v.got;
}

void ControllerSpec::set(std::string_view key, double value) {
  if (params_.use_count() > 1) params_ = ops_->copy(params_.get());  // copy on write
  KeyVisitor v{KeyVisitor::Mode::Set, key, value, &section_, {}, false, std::nullopt};
  ops_->keys(params_.get(), v);
  if (!v.found)
    throw Error(section_ + ": the '" + type() + "' controller has no parameter '" +
                std::string(key) + "'");
}

std::optional<double> ControllerSpec::effective(const Controller& built,
                                                std::string_view key) const {
  return ops_->effective(built, key, section_);
}

std::unique_ptr<Controller> ControllerSpec::build(const ControllerContext& ctx) const {
  return ops_->build(params_.get(), ctx);
}

std::vector<std::string> controller_types() {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  std::vector<std::string> out;
  for (const ControllerType& o : r.types) out.push_back(o.type);
  return out;
}

ControllerSpec read_controller(const TomlTable& section) {
  const std::string type = section.string("type");
  if (const ControllerType* o = find_type(type))
    return ControllerSpec(o, o->read(section), section.path());
  std::string list;
  for (const auto& n : controller_types()) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
  throw section.error("type", "unknown controller; known: " + list);
}

std::unique_ptr<Controller> build_controller(const TomlTable& sec, const ControllerSpec& spec,
                                             const ControllerContext& ctx) {
  // A ParameterError is reported as a ConfigError at the section's key it names
  // ("ridc.eps" -> key "eps" of the section).
  try {
    return spec.build(ctx);
  } catch (const ParameterError& e) {
    std::string key = e.field();
    const auto dot = key.rfind('.');
    if (dot != std::string::npos) key = key.substr(dot + 1);
    if (sec.contains(key)) throw sec.error(key, e.what());
    throw sec.error_at_path(sec.field(key), ParameterError::format_value(e.value()), e.what());
  }
}

std::unique_ptr<Controller> make_controller(const TomlTable& section,
                                            const ControllerContext& ctx) {
  return build_controller(section, read_controller(section), ctx);
}

}  // namespace pkmlab
