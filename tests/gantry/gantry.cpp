#include "tests/gantry/gantry.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/machines/leg_kinematics.hpp"
#include "core/machines/registry.hpp"
#include "core/parameter_ranges.hpp"

namespace pkmlab::testing::gantry {

void compute_kinematics(const Geometry& g, const Vec3& p, State& s,
                        const SingularityLimits& limits) {
  s.pf = p;
  s.qf = inverse_kinematics(g, p);
  finish_leg_jacobian(p, s.lambda, Mat3::Identity(), 1.0, limits, "lambda_i", s.Jf, s.Jf_inv);
}

Vec3 inverse_kinematics(const Geometry& g, const Vec3& p) {
  const Vec3 q = p - g.home();
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(q(i)) <= 2.0 * g.stroke))  // the rails end at twice the stroke
      throw KinematicsError(KinematicsError::Kind::Unreachable,
                            "point p = " + vec_text(p) + " m is unreachable: axis " +
                                std::to_string(i + 1) + " runs off its rail");
  return q;
}

FkResult forward_kinematics(const Geometry& g, const Vec3& q, const Vec3&, const FkOptions&) {
  return {Vec3(q + g.home()), 1};
}

Vec3 jdot_times_xdot(const Geometry&, const State&, const Vec3&) { return Vec3::Zero(); }
Mat3 jdot(const Geometry&, const State&, const Vec3&) { return Mat3::Zero(); }

SingularityMeasures singularity_measures(const State& s) {
  return leg_singularity_measures(s.lambda, Mat3::Identity(), s.Jf);
}

TrajectoryPoint G1Trajectory::sample(double t) const {
  const double w = 2.0 * kPi, r = 0.04, h = 0.02;
  TrajectoryPoint pt;
  pt.p = Vec3(r * std::sin(w * t), r * (1.0 - std::cos(w * t)), 0.5 + h * std::sin(2 * w * t));
  pt.v = Vec3(r * w * std::cos(w * t), r * w * std::sin(w * t), 2 * w * h * std::cos(2 * w * t));
  pt.a = Vec3(-r * w * w * std::sin(w * t), r * w * w * std::cos(w * t),
              -4 * w * w * h * std::sin(2 * w * t));
  return pt;
}

std::shared_ptr<const ParameterSpecs> parameter_specs() {
  static const auto specs = [] {
    auto s = std::make_shared<ParameterSpecs>();
    using K = ParameterKind;
    add_parameter_spec(*s, "machine.stroke", "m", K::Geometry, 0.3, "each axis' half stroke");
    add_parameter_spec(*s, "machine.g", "m/s^2", K::Gravity, 9.81, "gravity");
    add_parameter_spec(*s, "masses.m_x", "kg", K::Mass, 6.0, "carriage X");
    add_parameter_spec(*s, "masses.m_y", "kg", K::Mass, 3.0, "carriage Y");
    add_parameter_spec(*s, "masses.m_z", "kg", K::Mass, 1.5, "the quill and the platform");
    add_parameter_spec(*s, "model.mass_factor_w", "", K::Model, 0.5,
                       "w (no distal link: it enters nothing)");
    return std::shared_ptr<const ParameterSpecs>(std::move(s));
  }();
  return specs;
}

MachinePtr make(const ParameterSet& values) { return std::make_shared<GantryMachine>(values); }

GantryMachine::GantryMachine(const ParameterSet& values) : KinematicMachine(values) {
  check_parameter_ranges(parameters());
  const ParameterSet& p = parameters();
  for (const char* m : {"masses.m_x", "masses.m_y", "masses.m_z"})
    if (!std::isfinite(p[m])) throw ParameterError(m, p[m], "must be a finite mass");
  geom_ = {p["machine.stroke"], p["machine.g"], p["masses.m_x"], p["masses.m_y"], p["masses.m_z"]};
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) joints_[i] = {names[i], "m", "N", -geom_.stroke, geom_.stroke};
}

double GantryMachine::moving_mass(const ParameterSet& p, double payload_kg) const {
  return p["masses.m_x"] + p["masses.m_y"] + p["masses.m_z"] + payload_kg;
}

const std::vector<PassiveRateInfo>& GantryMachine::passive_rates() const {
  static const std::vector<PassiveRateInfo> none;
  return none;
}

std::unique_ptr<Trajectory> GantryMachine::default_trajectory() const {
  return std::make_unique<G1Trajectory>();
}

MassDistributionInfo GantryMachine::mass_distribution() const {
  return {"model.mass_factor_w", "mass_factor_w", {}, {}, "none: the gantry has no distal link"};
}

MechanismDrawing GantryMachine::drawing(const KinematicState& s) const {
  MechanismDrawing d;
  d.part_names = {"base", "rails", "carriages", "quill", "platform"};
  const Vec3 h = home(), p = s.p;
  const double r = 2.0 * geom_.stroke;
  d.segments.push_back({DrawingPart::Guides, Vec3(h.x() - r, 0, 0), Vec3(h.x() + r, 0, 0)});
  d.segments.push_back(
      {DrawingPart::Actuated, Vec3(p.x(), h.y() - r, 0), Vec3(p.x(), h.y() + r, 0)});
  d.segments.push_back({DrawingPart::Distal, Vec3(p.x(), p.y(), 0), p});
  d.joints = {p};
  return d;
}

void GantryMachine::task_space_dynamics(const KinematicState&, const TaskVector&,
                                        TaskSpaceDynamics& out) const {
  const Geometry& g = geom_;
  out.M = Vec3(g.m_x + g.m_y + g.m_z, g.m_y + g.m_z, g.m_z).asDiagonal();
  out.C.setZero(3, 3);
  out.G = Vec3(0.0, 0.0, g.m_z * g.g);
}

void GantryMachine::regressor(const KinematicState&, const TaskVector&, const TaskVector& a,
                              const TaskVector&, Regressor& Y) const {
  Y.setZero(3, 3);
  Y(0, 0) = a(0);
  Y(1, 1) = a(1);
  Y(2, 2) = a(2) + geom_.g;
}

ParamVector GantryMachine::theta() const {
  ParamVector t(3);
  t << geom_.m_x + geom_.m_y + geom_.m_z, geom_.m_y + geom_.m_z, geom_.m_z;
  return t;
}

void GantryMachine::prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                                       RigidBodyDynamics& out) const {
  TaskSpaceDynamics d;
  task_space_dynamics(s, xdot, d);
  out.M = d.M;
  out.h = d.G;
}

double GantryMachine::kinetic_energy(const KinematicState&, const TaskVector& v) const {
  const Geometry& g = geom_;
  return 0.5 * (g.m_x * v.x() * v.x() + g.m_y * (v.x() * v.x() + v.y() * v.y()) +
                g.m_z * v.squaredNorm());
}

double GantryMachine::potential_energy(const KinematicState& s) const {
  return geom_.m_z * geom_.g * s.p.z();
}

BaseParameterBounds GantryMachine::prototype_base_bounds() const {
  BaseParameterBounds b;
  b.positive = {0, 1, 2};
  b.fraction_gradient = ParamVector::Zero(3);
  b.fraction_offset = 0.5;
  b.fraction_name = "mass_factor_w";
  b.inertia_excess = 0;
  return b;
}

void register_gantry() {
  static const bool done = [] {
    register_machine({"gantry", "Cartesian gantry (test-only)", &parameter_specs, &make, "gantry"});
    return true;
  }();
  (void)done;
}

}  // namespace pkmlab::testing::gantry
