#include "experiments/config/controllers.hpp"

#include <cmath>
#include <utility>

#include "core/controllers/adaptive.hpp"
#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"

namespace pkmlab {

// The readers and the key visitor: a named namespace, not an anonymous one, because
// ControllerSpec::Ops refers to KeyVisitor (a unity build includes this file into another:
// -Wsubobject-linkage).
namespace controller_fields {

// Reads every field of a parameter struct from its section.
struct TomlReader {
  const TomlTable& sec;
  void number(std::string_view key, double& f, Bound b) const {
    const double v = sec.number(key, f);
    if (!b.contains(v)) throw sec.error(key, bound_text(b));
    f = v;
  }
  void optional_number(std::string_view key, std::optional<double>& f, Bound b) const {
    if (!sec.contains(key)) return;
    double v = 0;
    number(key, v, b);
    f = v;
  }
  void integer(std::string_view key, int& f, int lo, int hi) const {
    f = static_cast<int>(sec.integer_in(key, lo, hi, f));
  }
  void choice(std::string_view key, std::string& f,
              std::initializer_list<std::string_view> allowed) const {
    f = sec.choice(key, allowed, f);
  }
};

// Lists, reads or sets the numeric fields by key.
struct KeyVisitor {
  enum class Mode { List, Get, Set } mode;
  std::string_view key;
  double value = 0;  // Set: the new value
  const std::string* section = nullptr;
  std::vector<std::string> keys;
  bool found = false;
  std::optional<double> got;

  void check(std::string_view k, double v, Bound b) const {
    if (!std::isfinite(v) || !b.contains(v))
      throw ParameterError(*section + "." + std::string(k), v, bound_text(b));
  }
  void number(std::string_view k, double& f, Bound b) {
    if (mode == Mode::List) {
      keys.emplace_back(k);
      return;
    }
    if (k != key) return;
    found = true;
    if (mode == Mode::Get) got = f;
    if (mode == Mode::Set) {
      check(k, value, b);
      f = value;
    }
  }
  void optional_number(std::string_view k, std::optional<double>& f, Bound b) {
    if (mode == Mode::List) {
      keys.emplace_back(k);
      return;
    }
    if (k != key) return;
    found = true;
    if (mode == Mode::Get) got = f;
    if (mode == Mode::Set) {
      check(k, value, b);
      f = value;
    }
  }
  void integer(std::string_view k, int& f, int lo, int hi) {
    if (mode == Mode::List) {
      keys.emplace_back(k);
      return;
    }
    if (k != key) return;
    found = true;
    if (mode == Mode::Get) got = f;
    if (mode == Mode::Set) {
      if (!(value >= lo && value <= hi) || value != std::floor(value))
        throw ParameterError(
            *section + "." + std::string(k), value,
            "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      f = static_cast<int>(value);
    }
  }
  void choice(std::string_view, std::string&, std::initializer_list<std::string_view>) {}
};

template <class C, class P = typename C::Params>
std::optional<double> effective_value(const Controller& built, std::string_view key,
                                      const std::string& section) {
  if constexpr (requires(const C& c) { c.effective_params(); }) {
    P p = static_cast<const C&>(built).effective_params();
    KeyVisitor v{KeyVisitor::Mode::Get, key, 0.0, &section, {}, false, std::nullopt};
    p.visit(v);
    return v.got;
  } else {
    (void)built;
    (void)key;
    (void)section;
    return std::nullopt;
  }
}

}  // namespace controller_fields

using controller_fields::effective_value;
using controller_fields::KeyVisitor;
using controller_fields::TomlReader;

struct ControllerSpec::Ops {
  std::string type;
  std::shared_ptr<void> (*read)(const TomlTable&);
  void (*keys)(void*, KeyVisitor&);
  std::unique_ptr<Controller> (*build)(const void*, const ControllerContext&);
  std::optional<double> (*effective)(const Controller&, std::string_view, const std::string&);
  std::shared_ptr<void> (*copy)(const void*);
};

namespace {

template <class C>
ControllerSpec::Ops ops_for(std::string type) {
  using P = typename C::Params;
  ControllerSpec::Ops o;
  o.type = std::move(type);
  o.read = [](const TomlTable& sec) -> std::shared_ptr<void> {
    auto p = std::make_shared<P>();
    p->visit(TomlReader{sec});
    return p;
  };
  o.keys = [](void* p, KeyVisitor& v) { static_cast<P*>(p)->visit(v); };
  o.build = [](const void* p, const ControllerContext& ctx) -> std::unique_ptr<Controller> {
    return std::make_unique<C>(ctx, *static_cast<const P*>(p));
  };
  o.effective = &effective_value<C>;
  o.copy = [](const void* p) -> std::shared_ptr<void> {
    return std::make_shared<P>(*static_cast<const P*>(p));
  };
  return o;
}

// The controllers pkmlab knows. A new controller: one file in core/controllers/ (a class with
// `using Params = ...` and a constructor (const ControllerContext&, const Params&)) and one line
// here.
const std::vector<ControllerSpec::Ops>& controller_registry() {
  static const std::vector<ControllerSpec::Ops> r = {
      ops_for<InverseDynamicsController>("idc"),
      ops_for<RobustInverseDynamicsController>("ridc"),
      ops_for<PassivityBasedRobustController>("pbrc"),
      ops_for<PdGravityController>("pd_gravity"),
      ops_for<AdaptiveController>("adaptive"),
  };
  return r;
}

}  // namespace

ControllerSpec::ControllerSpec(const Ops* ops, std::shared_ptr<void> params, std::string section)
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
  std::vector<std::string> out;
  for (const auto& o : controller_registry()) out.push_back(o.type);
  return out;
}

ControllerSpec read_controller(const TomlTable& section) {
  const std::string type = section.string("type");
  for (const auto& o : controller_registry())
    if (o.type == type) return ControllerSpec(&o, o.read(section), section.path());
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
