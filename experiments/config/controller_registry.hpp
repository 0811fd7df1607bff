// The registry of controllers: what a configuration's `type = "..."` of a controller section
// names. pkmlab's own controllers are registered in controllers.cpp; a user's controller (a
// program or library built against the installed headers) is added with one call before any
// configuration is read:
//
//   pkmlab::register_controller(pkmlab::controller_type<MyController>("mine"));
//
// MyController needs `using Params = ...` (a struct with defaults in its initialisers and a
// visit() declaring its fields: core/controllers/context.hpp) and a constructor
// (const ControllerContext&, const Params&). The reader, the key access of the gain optimisation
// and the robust design, and the controller contract test all work from that one visit().
#pragma once

#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/control.hpp"
#include "core/controllers/context.hpp"
#include "core/errors.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab {

// The visitors of a parameter struct's visit(): a named namespace, not an anonymous one, because
// ControllerType refers to KeyVisitor (a unity build includes this header into several files of a
// target: -Wsubobject-linkage).
namespace controller_fields {

// Reads every field of a parameter struct from its section.
struct TomlReader {
  const TomlTable& sec;
  void number(std::string_view key, double& f, Bound b, std::string_view = {}) const {
    const double v = sec.number(key, f);
    if (!b.contains(v)) throw sec.error(key, bound_text(b));
    f = v;
  }
  void optional_number(std::string_view key, std::optional<double>& f, Bound b,
                       std::string_view = {}) const {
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

  // Whether the visit is at `k` (List: records it and says no). Get and Set read or write the
  // field through the callbacks.
  bool at(std::string_view k) {
    if (mode == Mode::List) {
      keys.emplace_back(k);
      return false;
    }
    if (k != key) return false;
    found = true;
    return true;
  }
  template <class F>
  void real(std::string_view k, F& f, Bound b) {
    if (!at(k)) return;
    if (mode == Mode::Get) got = f;
    if (mode == Mode::Set) {
      require_in_bound(*section + "." + std::string(k), value, b);
      f = value;
    }
  }
  void number(std::string_view k, double& f, Bound b, std::string_view) { real(k, f, b); }
  void optional_number(std::string_view k, std::optional<double>& f, Bound b, std::string_view) {
    real(k, f, b);
  }
  void integer(std::string_view k, int& f, int lo, int hi) {
    if (!at(k)) return;
    if (mode == Mode::Get) got = f;
    if (mode == Mode::Set) {
      require_integer_in(*section + "." + std::string(k), value, lo, hi);
      f = static_cast<int>(value);
    }
  }
  void choice(std::string_view, std::string&, std::initializer_list<std::string_view>) {}
};

template <class C, class P = typename C::Params>
std::optional<double> effective_value(const Controller& built, std::string_view key,
                                      const std::string& section) {
  if constexpr (requires(const C& c) { c.effective_params(); }) {
    const auto* c = dynamic_cast<const C*>(&built);
    if (c == nullptr) return std::nullopt;  // a controller of another type
    P p = c->effective_params();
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

// One registered controller: its type name and what reads, accesses and builds its parameters.
struct ControllerType {
  std::string type;
  std::shared_ptr<void> (*read)(const TomlTable&) = nullptr;
  void (*keys)(void*, controller_fields::KeyVisitor&) = nullptr;
  std::unique_ptr<Controller> (*build)(const void*, const ControllerContext&) = nullptr;
  std::optional<double> (*effective)(const Controller&, std::string_view,
                                     const std::string&) = nullptr;
  std::shared_ptr<void> (*copy)(const void*) = nullptr;
};

// The registry entry of controller C under `type` (C: `using Params`, a constructor
// (const ControllerContext&, const Params&); an `effective_params()` where the controller derives
// optional values).
template <class C>
ControllerType controller_type(std::string type) {
  using P = typename C::Params;
  ControllerType o;
  o.type = std::move(type);
  o.read = [](const TomlTable& sec) -> std::shared_ptr<void> {
    auto p = std::make_shared<P>();
    p->visit(controller_fields::TomlReader{sec});
    return p;
  };
  o.keys = [](void* p, controller_fields::KeyVisitor& v) { static_cast<P*>(p)->visit(v); };
  o.build = [](const void* p, const ControllerContext& ctx) -> std::unique_ptr<Controller> {
    return std::make_unique<C>(ctx, *static_cast<const P*>(p));
  };
  o.effective = &controller_fields::effective_value<C>;
  o.copy = [](const void* p) -> std::shared_ptr<void> {
    return std::make_shared<P>(*static_cast<const P*>(p));
  };
  return o;
}

// Adds a controller to the registry. Throws Error for an empty or already registered type name
// (or one that is not a plain identifier of lower-case letters, digits and '_'). Call it before
// reading configurations; the registry is not meant to change while runs are being assembled.
void register_controller(ControllerType type);

// The registered type names, pkmlab's own first, then the added ones in their order.
std::vector<std::string> controller_types();

}  // namespace pkmlab
