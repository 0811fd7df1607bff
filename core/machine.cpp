#include "core/machine.hpp"

#include <cmath>
#include <cstdio>
#include <typeinfo>

#include "core/errors.hpp"

namespace pkmlab {

ParameterSet::ParameterSet(std::shared_ptr<const ParameterSpecs> specs) : specs_(std::move(specs)) {
  values_.reserve(specs_->size());
  for (const ParameterSpec& s : *specs_) values_.push_back(s.default_value);
}

bool ParameterSet::contains(std::string_view name) const {
  if (!specs_) return false;
  for (const ParameterSpec& s : *specs_)
    if (s.name == name) return true;
  return false;
}

std::size_t ParameterSet::index(std::string_view name) const {
  if (specs_)
    for (std::size_t i = 0; i < specs_->size(); ++i)
      if ((*specs_)[i].name == name) return i;
  std::string known;
  if (specs_)
    for (const ParameterSpec& s : *specs_) known += (known.empty() ? "" : ", ") + s.name;
  throw Error("unknown machine parameter '" + std::string(name) + "' (known: " + known + ")");
}

const std::string& ParameterSet::choice(std::string_view name) const {
  const std::size_t i = index(name);
  const ParameterSpec& s = (*specs_)[i];
  const double v = values_[i];
  if (s.kind != ParameterKind::Choice || !(v >= 0) || v >= static_cast<double>(s.choices.size()) ||
      v != std::floor(v))
    throw ParameterError(s.name, v, "not one of the parameter's choices");
  return s.choices[static_cast<std::size_t>(v)];
}

void check_parameter_ranges(const ParameterSet& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParameterSpec& s = p.specs()[i];
    const double v = p.at(i);
    if (s.kind == ParameterKind::Choice || is_derived(v)) continue;
    const bool ok = std::isfinite(v) && (s.lower_open ? v > s.lower : v >= s.lower) && v <= s.upper;
    if (ok) continue;
    std::string range = std::string(s.lower_open ? "(" : "[") +
                        ParameterError::format_value(s.lower) + ", " +
                        ParameterError::format_value(s.upper) + "]";
    if (!s.unit.empty()) range += " " + s.unit;
    throw ParameterError(
        s.name, v,
        "must lie in " + range + (s.range_reason.empty() ? "" : " (" + s.range_reason + ")"));
  }
}

void check_mass_ratio(std::initializer_list<NamedMass> bodies) {
  const NamedMass* lightest = bodies.begin();
  const NamedMass* heaviest = bodies.begin();
  for (const NamedMass& b : bodies) {
    if (b.kg < lightest->kg) lightest = &b;
    if (b.kg > heaviest->kg) heaviest = &b;
  }
  const auto g6 = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  if (heaviest->kg > 1e4 * lightest->kg)
    throw ParameterError(lightest->field, lightest->kg,
                         std::string(heaviest->field) + " = " + g6(heaviest->kg) +
                             " kg is more than 1e4 times " + lightest->field + " = " +
                             g6(lightest->kg) +
                             " kg (the heaviest and the lightest body): the models are not meant "
                             "for such ratios",
                         heaviest->field, heaviest->kg);
}

std::shared_ptr<const Machine> Machine::with_parameter(std::string_view name, double value) const {
  ParameterSet p = params_;
  p.set(name, value);
  return with_parameters(p);
}

std::shared_ptr<const Machine> Machine::with_masses_scaled(double factor) const {
  ParameterSet p = params_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParameterKind k = p.specs()[i].kind;
    if (k == ParameterKind::Mass || k == ParameterKind::Inertia) p.set(i, p.at(i) * factor);
  }
  return with_parameters(p);
}

std::shared_ptr<const Machine> Machine::with_payload(double kg, double gyration_m) const {
  return with_parameters(with_payload(params_, kg, gyration_m));
}

ParameterSet Machine::with_payload(ParameterSet p, double kg, double gyration_m) const {
  const std::size_t i = p.index(platform_mass_parameter());
  p.set(i, p.at(i) + kg);
  if (gyration_m != 0.0) {
    const std::vector<std::string> inertia = platform_inertia_parameters();
    if (!(gyration_m > 0.0) || inertia.empty())
      throw ParameterError(
          "payload.radius_of_gyration_m", gyration_m,
          inertia.empty() ? "the machine's platform does not turn" : "must be non-negative");
    for (const std::string& name : inertia) {
      const std::size_t k = p.index(name);
      p.set(k, p.at(k) + kg * gyration_m * gyration_m);
    }
  }
  return p;
}

std::shared_ptr<const Machine> Machine::without_drive_inertia(double fraction) const {
  const DriveInertia d = drive_inertia();
  if (d.parameters.empty() || !(d.value > 0.0))
    throw Error("the '" + type() + "' machine declares no drive inertia to move to a motor side");
  if (!(fraction >= 0.0 && fraction <= 1.0))
    throw ParameterError("effects.structural_mode.motor_fraction", fraction, "must lie in [0, 1]");
  ParameterSet p = params_;
  for (const std::string& name : d.parameters) {
    const std::size_t i = p.index(name);
    p.set(i, p.at(i) * (1.0 - fraction));
  }
  return with_parameters(p);
}

namespace {

// The error of joint j at q beyond its range, at the pose p (out of line: the check runs at every
// evaluation, the throw almost never).
[[noreturn, gnu::cold, gnu::noinline]] void throw_joint_limit(const Machine& m, const JointInfo& j,
                                                              double q, const TaskPose& p) {
  const double excess = q < j.lower ? j.lower - q : q - j.upper;
  throw KinematicsError(KinematicsError::Kind::JointLimit,
                        "joint " + j.name + " = " + ParameterError::format_value(q) + " " + j.unit +
                            " lies outside its range [" + ParameterError::format_value(j.lower) +
                            ", " + ParameterError::format_value(j.upper) + "] " + j.unit + " by " +
                            ParameterError::format_value(excess) + " " + j.unit + " (at " +
                            m.pose_text(p) + ")");
}

}  // namespace

void Machine::check_joint_limits(const KinematicState& s) const {
  const JointInfos& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    const double q = s.q(static_cast<Eigen::Index>(i));
    if (!(q >= js[i].lower && q <= js[i].upper)) throw_joint_limit(*this, js[i], q, s.p);
  }
}

// The four model evaluations, each written once and run in fixed-size arithmetic for the
// machines' dimensions (with_dimension): the results are those of the fixed types.
JointVector Machine::simplified_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                 const TaskVector& xddot) const {
  TaskSpaceDynamics d;
  task_space_dynamics(s, xdot, d);
  return with_dimension(d.M.rows(), [&](auto n) -> JointVector {
    return as_dim<n()>(s.J_inv).transpose() *
           (as_dim<n()>(d.M) * as_dim<n()>(xddot) + as_dim<n()>(d.C) * as_dim<n()>(xdot) +
            as_dim<n()>(d.G));
  });
}

TaskVector Machine::simplified_forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                const JointVector& f) const {
  TaskSpaceDynamics d;
  task_space_dynamics(s, xdot, d);
  return with_dimension(d.M.rows(), [&](auto n) -> TaskVector {
    // Solved into the fixed-size type (Eigen unrolls its triangular solves there).
    const typename Dim<n()>::Vector a =
        typename Dim<n()>::Matrix(as_dim<n()>(d.M))
            .llt()
            .solve(as_dim<n()>(s.J).transpose() * as_dim<n()>(f) -
                   as_dim<n()>(d.C) * as_dim<n()>(xdot) - as_dim<n()>(d.G));
    return a;
  });
}

JointVector Machine::prototype_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                const TaskVector& xddot) const {
  RigidBodyDynamics d;
  prototype_dynamics(s, xdot, d);
  return with_dimension(d.M.rows(), [&](auto n) -> JointVector {
    return as_dim<n()>(s.J_inv).transpose() *
           (as_dim<n()>(d.M) * as_dim<n()>(xddot) + as_dim<n()>(d.h));
  });
}

TaskVector Machine::prototype_forward_dynamics(const KinematicState& s, const TaskVector& xdot,
                                               const JointVector& f) const {
  RigidBodyDynamics d;
  prototype_dynamics(s, xdot, d);
  return with_dimension(d.M.rows(), [&](auto n) -> TaskVector {
    const typename Dim<n()>::Vector a =
        typename Dim<n()>::Matrix(as_dim<n()>(d.M))
            .llt()
            .solve(as_dim<n()>(s.J).transpose() * as_dim<n()>(f) - as_dim<n()>(d.h));
    return a;
  });
}

// Out of line: inlined into a caller whose f_x GCC 12 knows to hold 3 values, the 6-coordinate
// branch trips -Wmaybe-uninitialized.
JointVector joint_forces(const KinematicState& s, const TaskVector& f_x) {
  return with_square_dimension(s.J_inv, [&](auto n) -> JointVector {
    return as_dim<n()>(s.J_inv).transpose() * as_dim<n()>(f_x);
  });
}

std::string Machine::pose_text(const TaskPose& x) const {
  const TaskVector c = task_space().to_file(x);
  const auto& coords = task_space().coordinates();
  std::string text;
  for (int i = 0; i < c.size(); ++i) {
    const bool first = i == 0, new_unit = first || coords[i].unit != coords[i - 1].unit;
    const bool last_of_unit = i + 1 == c.size() || coords[i + 1].unit != coords[i].unit;
    text += (first ? "" : new_unit ? " " : ", ");
    if (new_unit) text += (first ? "p = [" : "angles = [");
    text += ParameterError::format_value(c(i));
    if (last_of_unit) text += "] " + coords[i].unit;
  }
  return text;
}

void require_same_type(const Machine& a, const Machine& b, const std::string& what) {
  if (a.type() != b.type() || typeid(a) != typeid(b))
    throw Error(what + ": machines of different types ('" + a.type() + "' and '" + b.type() + "')");
}

}  // namespace pkmlab
