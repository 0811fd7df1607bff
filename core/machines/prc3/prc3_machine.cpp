#include "core/machines/prc3/prc3_machine.hpp"

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/parameter_ranges.hpp"
#include "core/random_streams.hpp"

namespace pkmlab::prc3 {

namespace {

// Stream purposes of the drawable parameters (Monte Carlo): core/random_streams.hpp.
constexpr std::uint64_t kStreamMp = random_stream("prc3.masses.m_p"),
                        kStreamMs = random_stream("prc3.masses.m_s"),
                        kStreamMl = random_stream("prc3.masses.m_l"),
                        kStreamLegCom = random_stream("prc3.prototype.leg_com_fraction"),
                        kStreamLegInertia = random_stream("prc3.prototype.leg_inertia");

}  // namespace

Prc3Machine::Parts Prc3Machine::parts_of(const ParameterSet& p) {
  Parts out{MachineParams{}, RigidBodyModel{}, SimplifiedModel{}};
  MachineParams& m = out.machine;
  m.a = p["machine.a"];
  m.b = p["machine.b"];
  m.l = p["machine.l"];
  m.alpha = p["machine.alpha_deg"] * kPi / 180.0;
  m.d_max = p["machine.d_max"];
  m.s_max = p["machine.s_max"];
  m.g = p["machine.g"];
  m.masses.m_p = p["masses.m_p"];
  m.masses.m_s = p["masses.m_s"];
  m.masses.m_l = p["masses.m_l"];
  out.prototype.masses = m.masses;
  out.prototype.g = m.g;
  out.prototype.leg_com_fraction = p["prototype.leg_com_fraction"];
  const double inertia = p["prototype.leg_inertia"];
  out.prototype.leg_inertia = is_derived(inertia) ? m.masses.m_l * m.l * m.l / 12.0 : inertia;
  out.model.masses = m.masses;
  out.model.g = m.g;
  out.model.mass_factor_w = p["model.mass_factor_w"];
  out.model.ml_reading =
      p.choice("model.ml_reading") == "printed" ? MlReading::Printed : MlReading::Consistent;
  return out;
}

namespace {

ParameterSet resolved(ParameterSet p, const RigidBodyModel& proto) {
  p.set("prototype.leg_inertia", proto.leg_inertia);
  return p;
}

}  // namespace

std::shared_ptr<const ParameterSpecs> parameter_specs() {
  using K = ParameterKind;
  static const auto specs = [] {
    auto s = std::make_shared<ParameterSpecs>();
    // The ranges the models are meant for: core/parameter_ranges.hpp.
    const auto add = [&](std::string name, std::string unit, K kind, double def,
                         std::string description) {
      return add_parameter_spec(*s, std::move(name), std::move(unit), kind, def,
                                std::move(description));
    };
    const auto drawn = set_drawn;
    add("machine.a", "m", K::Geometry, 0.336, "base circle radius");
    add("machine.b", "m", K::Geometry, 0.152, "platform circle radius");
    add("machine.l", "m", K::Geometry, 0.400, "leg length");
    ParameterSpec* alpha =
        add("machine.alpha_deg", "deg", K::Geometry, 30.0, "actuator (rail) layout angle");
    alpha->lower = 0.0, alpha->upper = 90.0, alpha->range_reason = "";
    add("machine.d_max", "m", K::Geometry, 0.310, "actuator stroke");
    add("machine.s_max", "m", K::Geometry, 0.250, "C-joint stroke");
    add("machine.stroke_home_fraction", "", K::Fraction, 0.5,
        "where home lies along each actuator's stroke: d in [-f d_max, (1 - f) d_max]");
    add("machine.c_stroke_home_fraction", "", K::Fraction, 0.5,
        "where home lies along each C joint's stroke: s in [-f s_max, (1 - f) s_max]");
    add("machine.g", "m/s^2", K::Gravity, 9.807, "gravity (Table 1)");
    drawn(add("masses.m_p", "kg", K::Mass, 3.982, "platform"), DrawMode::Relative, "m_p", kStreamMp,
          "m_p_kg", "m_p (true platform mass)");
    drawn(add("masses.m_s", "kg", K::Mass, 1.297, "one slider"), DrawMode::Relative, "m_s",
          kStreamMs, "m_s_kg", "m_s (true slider mass)");
    drawn(add("masses.m_l", "kg", K::Mass, 0.906, "one leg"), DrawMode::Relative, "m_l", kStreamMl,
          "m_l_kg", "m_l (true leg mass)");
    drawn(add("prototype.leg_com_fraction", "", K::Fraction, 0.5,
              "c, the legs' centre of mass at C_i + c (B_i - C_i)"),
          DrawMode::Absolute, "leg_com_fraction", kStreamLegCom, "leg_com_fraction",
          "leg centre of mass c");
    ParameterSpec* inertia = add("prototype.leg_inertia", "kg m^2", K::Inertia, NAN,
                                 "the legs' centroidal inertia about s_i0; \"rod\" = m_l l^2 / 12");
    inertia->derived_keyword = "rod";
    inertia->scales_with = "masses.m_l";
    drawn(inertia, DrawMode::Relative, "leg_inertia", kStreamLegInertia, "leg_inertia_kg_m2",
          "leg inertia (after scaling with m_l)");
    add("model.mass_factor_w", "", K::Model, 0.58, "w, the simplified model's mass factor");
    ParameterSpec* reading = add("model.ml_reading", "", K::Choice, 0.0,
                                 "M_l of Eq. 20a: w m_l I (consistent) or m_l/2 I (printed)");
    reading->choices = {"consistent", "printed"};
    return std::shared_ptr<const ParameterSpecs>(std::move(s));
  }();
  return specs;
}

MachinePtr make(const ParameterSet& values) { return std::make_shared<Prc3Machine>(values); }

std::shared_ptr<const Prc3Machine> Prc3Machine::make(const MachineParams& machine,
                                                     const RigidBodyModel& prototype,
                                                     const SimplifiedModel& model) {
  ParameterSet p(parameter_specs());
  p.set("machine.a", machine.a);
  p.set("machine.b", machine.b);
  p.set("machine.l", machine.l);
  p.set("machine.alpha_deg", machine.alpha * 180.0 / kPi);
  p.set("machine.d_max", machine.d_max);
  p.set("machine.s_max", machine.s_max);
  p.set("machine.g", machine.g);
  p.set("masses.m_p", machine.masses.m_p);
  p.set("masses.m_s", machine.masses.m_s);
  p.set("masses.m_l", machine.masses.m_l);
  p.set("prototype.leg_com_fraction", prototype.leg_com_fraction);
  p.set("prototype.leg_inertia", prototype.leg_inertia);
  p.set("model.mass_factor_w", model.mass_factor_w);
  p.set("model.ml_reading", model.ml_reading == MlReading::Printed ? 1.0 : 0.0);
  RigidBodyModel proto = prototype;
  proto.masses = machine.masses;
  proto.g = machine.g;
  SimplifiedModel mod = model;
  mod.masses = machine.masses;
  mod.g = machine.g;
  // The typed parts as given (alpha in radians exactly); the set records them in degrees.
  return std::shared_ptr<const Prc3Machine>(new Prc3Machine(machine, proto, mod, p));
}

Prc3Machine::Prc3Machine(const ParameterSet& values) : Prc3Machine(parts_of(values), values) {}

Prc3Machine::Prc3Machine(const Parts& parts, const ParameterSet& values)
    : Prc3Machine(parts.machine, parts.prototype, parts.model, values) {}

Prc3Machine::Prc3Machine(const MachineParams& machine, const RigidBodyModel& prototype,
                         const SimplifiedModel& model, const ParameterSet& values)
    : KinematicMachine(resolved(values, prototype)),
      geom_(Geometry::make(machine)),
      proto_(prototype),
      model_(model),
      joints_(3) {
  // The ranges first: a value outside them is named before anything derived from it (a leg
  // length of 1e300 m before the rod inertia it makes infinite).
  check_parameter_ranges(parameters());
  proto_.validate();
  model_.validate();
  // Bodies whose masses differ by more than 1e4 make the models' matrices ill-conditioned.
  const Masses& m = machine.masses;
  check_mass_ratio({{"masses.m_p", m.m_p}, {"masses.m_s", m.m_s}, {"masses.m_l", m.m_l}});
  const ParameterSet& p = parameters();
  const double f = p["machine.stroke_home_fraction"], fc = p["machine.c_stroke_home_fraction"];
  for (int i = 0; i < 3; ++i)
    joints_[i] = JointInfo{std::string(1, 'd') + std::to_string(i + 1), "m", "N",
                           -f * machine.d_max, (1.0 - f) * machine.d_max};
  c_lower_ = -fc * machine.s_max;
  c_upper_ = (1.0 - fc) * machine.s_max;
}

MachinePtr Prc3Machine::with_parameters(const ParameterSet& p) const {
  return std::make_shared<Prc3Machine>(p);
}

// Legs as two point masses, (1 - w) m_l at C_i and w m_l at B_i: c = w, I = w (1 - w) m_l l^2
// (RigidBodyModel::point_mass_legs).
MachinePtr Prc3Machine::with_lumped_prototype() const {
  const RigidBodyModel lumped = RigidBodyModel::point_mass_legs(
      geom_.params().masses, model_.mass_factor_w, geom_.l(), geom_.params().g);
  return make(geom_.params(), lumped, model_);
}

double Prc3Machine::moving_mass(const ParameterSet& p, double payload_kg) const {
  return p["masses.m_p"] + payload_kg + 3.0 * p["masses.m_s"] + 3.0 * p["masses.m_l"];
}

// The sliders (joints()), then the C joints' strokes s_i = -s_i0^T p (Eq. 3).
namespace {

// C joint i's stroke s beyond [lo, hi] (out of line: the check runs at every evaluation).
[[noreturn, gnu::cold, gnu::noinline]] void throw_stroke_limit(int i, double s, double lo,
                                                               double hi) {
  const double excess = s < lo ? lo - s : s - hi;
  throw KinematicsError(KinematicsError::Kind::JointLimit,
                        "C joint " + std::to_string(i + 1) +
                            " stroke s = " + ParameterError::format_value(s) +
                            " m lies outside its range [" + ParameterError::format_value(lo) +
                            ", " + ParameterError::format_value(hi) + "] m by " +
                            ParameterError::format_value(excess) + " m");
}

}  // namespace

void Prc3Machine::check_joint_limits(const KinematicState& ks) const {
  Machine::check_joint_limits(ks);
  for (int i = 0; i < 3; ++i) {
    const double s = -geom_.s0(i).dot(state(ks).pf);
    if (!(s >= c_lower_ && s <= c_upper_)) throw_stroke_limit(i, s, c_lower_, c_upper_);
  }
}

const std::vector<PassiveRateInfo>& Prc3Machine::passive_rates() const {
  static const std::vector<PassiveRateInfo> rates = [] {
    std::vector<PassiveRateInfo> r;
    const auto joint = [](char kind, int i) {
      std::string s(1, kind);
      s += std::to_string(i);
      return s;
    };
    for (int i = 1; i <= 3; ++i) r.push_back({joint('R', i), "rad/s", joint('R', i)});
    for (int i = 1; i <= 3; ++i) r.push_back({joint('C', i) + "_rotation", "rad/s", joint('C', i)});
    for (int i = 1; i <= 3; ++i) r.push_back({joint('C', i) + "_slide", "m/s", joint('C', i)});
    return r;
  }();
  return rates;
}

// R joint i: the leg's rotation about s_i0 relative to the slider, theta_dot_i =
// n_i^T (v_B - v_C) / l (docs/MODEL.md section 4). C joint i: the same rotation relative to the
// platform (which does not rotate), and the slide s_dot_i = -s_i0^T x_dot (Eq. 3).
void Prc3Machine::passive_jacobian(const KinematicState& ks, PassiveJacobian& Jp) const {
  const State& s = state(ks);
  Jp.resize(9, 3);
  for (int i = 0; i < 3; ++i) {
    const Mat3 JC = geom_.d0(i) * s.Jf.row(i);
    const Eigen::RowVector3d Jth = s.n[i].transpose() * (geom_.P(i) - JC) / geom_.l();
    Jp.row(i) = Jth;
    Jp.row(3 + i) = Jth;
    Jp.row(6 + i) = -geom_.s0(i).transpose();
  }
}

std::unique_ptr<Trajectory> Prc3Machine::default_trajectory() const {
  return std::make_unique<HelixTrajectory>(geom_.h0());
}

MassDistributionInfo Prc3Machine::mass_distribution() const {
  const double c = proto_.leg_com_fraction, l = geom_.l();
  MassDistributionInfo info;
  info.parameter = "prototype.leg_com_fraction";
  info.key = "leg_com_fraction";
  info.prototype = {{"leg_com_fraction", c},
                    {"leg_inertia_kg_m2", proto_.leg_inertia},
                    {"leg_inertia_of_two_point_masses_at_c_kg_m2",
                     c * (1 - c) * geom_.params().masses.m_l * l * l}};
  info.kept = {{"leg_inertia_kg_m2", proto_.leg_inertia}};
  info.method =
      "bisection on the prototype's leg_com_fraction c in [0, 1], the centroidal inertia kept; "
      "each step a full NLopt search for w*";
  return info;
}

void Prc3Machine::task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                                      TaskSpaceDynamics& out) const {
  prc3::task_space_dynamics(geom_, model_, state(s), xdot, out);
}

void Prc3Machine::regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                            const TaskVector& v, Regressor& Y) const {
  Y = prc3::regressor(geom_, model_, state(s), xdot, a, v);
}

ParamVector Prc3Machine::theta() const { return model_.theta(); }

std::vector<std::string> Prc3Machine::theta_names() const { return {"m_bar_s", "m_bar_p", "m_l"}; }

JointVector Prc3Machine::per_leg_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                  const TaskVector& xddot,
                                                  const JointVector& w) const {
  return prc3::per_leg_inverse_dynamics(geom_, model_, w, state(s), xdot, xddot);
}

void Prc3Machine::prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                                     RigidBodyDynamics& out) const {
  rigid_body_dynamics(geom_, proto_, state(s), xdot, out);
}

double Prc3Machine::kinetic_energy(const KinematicState& s, const TaskVector& xdot) const {
  return prc3::kinetic_energy(geom_, proto_, state(s), xdot);
}

double Prc3Machine::potential_energy(const KinematicState& s) const {
  return prc3::potential_energy(geom_, proto_, state(s));
}

std::vector<std::string> Prc3Machine::prototype_base_names() const {
  return {"m_s + (1 - c) m_l", "m_p + 3 c m_l", "c m_l", "Delta I"};
}

ParamVector Prc3Machine::prototype_base_theta() const { return base_parameters(proto_, geom_.l()); }

void Prc3Machine::prototype_regressor(const KinematicState& s, const TaskVector& xdot,
                                      const TaskVector& xddot, Regressor& Y) const {
  Y = base_regressor(geom_, state(s), xdot, xddot);
}

// The consistent reading's column -w s_0^T s_0 a carries m_l: its base parameter is w m_l. The
// printed reading's 1/2 is the base model's only at w = 1/2.
ParamVector Prc3Machine::lumped_in_base(const ParamVector& theta) const {
  if (theta.size() != 3) throw Error("prc3: the simplified model has 3 parameters");
  return Eigen::Vector4d(theta(0), theta(1), model_.ml_coefficient() * theta(2), 0.0);
}

BaseParameterBounds Prc3Machine::prototype_base_bounds() const {
  BaseParameterBounds b;
  b.positive = {0, 1, 2};
  const double m_l = geom_.params().masses.m_l;
  b.fraction_gradient = Eigen::Vector4d(0.0, 0.0, 1.0 / m_l, 0.0);
  b.fraction_name = "leg_com_fraction";
  b.inertia_excess = 3;
  b.link_mass = m_l;
  b.link_length = geom_.l();
  return b;
}

}  // namespace pkmlab::prc3
