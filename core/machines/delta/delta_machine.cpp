#include "core/machines/delta/delta_machine.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "core/errors.hpp"
#include "core/machines/delta/delta_d1.hpp"
#include "core/parameter_ranges.hpp"
#include "core/random_streams.hpp"

namespace pkmlab::delta {

namespace {

// Stream purposes of the drawable parameters (Monte Carlo): core/random_streams.hpp.
constexpr std::uint64_t kStreamMPlatform = random_stream("delta.masses.m_platform"),
                        kStreamMArm = random_stream("delta.masses.m_arm"),
                        kStreamMElbow = random_stream("delta.masses.m_elbow"),
                        kStreamMBar = random_stream("delta.masses.m_bar"),
                        kStreamForearmCom = random_stream("delta.prototype.forearm_com_fraction"),
                        kStreamBarInertia = random_stream("delta.prototype.bar_inertia"),
                        kStreamArmInertia = random_stream("delta.arm.inertia");

constexpr double kDeg = kPi / 180.0;

struct Parts {
  MachineParams machine;
  RigidBodyModel prototype;
  SimplifiedModel model;
};

Parts parts_of(const ParameterSet& p) {
  Parts out;
  MachineParams& m = out.machine;
  m.r0 = p["machine.r0"];
  m.r3 = p["machine.r3"];
  m.l1 = p["machine.l1"];
  m.l2 = p["machine.l2"];
  m.q_min = p["machine.q_min_deg"] * kDeg;
  m.q_max = p["machine.q_max_deg"] * kDeg;
  m.g = p["machine.g"];
  m.masses.m_platform = p["masses.m_platform"];
  m.masses.m_arm = p["masses.m_arm"];
  m.masses.m_elbow = p["masses.m_elbow"];
  m.masses.m_bar = p["masses.m_bar"];
  m.arm.com_distance = p["arm.com_distance"];
  m.arm.inertia = p["arm.inertia"];
  m.arm.gear_ratio = p["drive.gear_ratio"];
  m.arm.gearbox_inertia = p["drive.gearbox_inertia"];
  m.arm.motor_inertia = p["drive.motor_inertia"];
  out.prototype.forearm_com_fraction = p["prototype.forearm_com_fraction"];
  out.prototype.bar_inertia = p["prototype.bar_inertia"];
  out.prototype.bar_axial_inertia = p["prototype.bar_axial_inertia"];
  out.model.mass_factor_w = p["model.mass_factor_w"];
  return out;
}

Geometry checked_geometry(const Parts& parts) {
  Geometry g = Geometry::make(parts.machine);
  parts.prototype.validate();
  parts.model.validate();
  return g;
}

}  // namespace

std::shared_ptr<const ParameterSpecs> parameter_specs() {
  using K = ParameterKind;
  static const auto specs = [] {
    auto s = std::make_shared<ParameterSpecs>();
    const auto add = [&](std::string name, std::string unit, K kind, double def,
                         std::string description) {
      return add_parameter_spec(*s, std::move(name), std::move(unit), kind, def,
                                std::move(description));
    };
    const auto drawn = set_drawn;
    add("machine.r0", "m", K::Geometry, 0.330, "motor axes' distance from the base centre");
    add("machine.r3", "m", K::Geometry, 0.125,
        "platform joints' distance from the platform centre");
    add("machine.l1", "m", K::Geometry, 0.420, "upper arm length (motor axis to elbow)");
    add("machine.l2", "m", K::Geometry, 1.055, "forearm length (elbow to platform joint)");
    // (add() returns a pointer into the vector: use it before the next add.)
    const auto angle = [](ParameterSpec* q) {
      q->lower = -180.0, q->upper = 180.0, q->lower_open = true;
      q->range_reason = "an angle";
    };
    angle(add("machine.q_min_deg", "deg", K::Geometry, -40.0,
              "joint range, lower end (q: the upper arm's angle below the horizontal)"));
    angle(add("machine.q_max_deg", "deg", K::Geometry, 90.0, "joint range, upper end"));
    add("machine.g", "m/s^2", K::Gravity, 9.81, "gravity");
    drawn(add("masses.m_platform", "kg", K::Mass, 2.916, "platform"), DrawMode::Relative,
          "m_platform", kStreamMPlatform, "m_platform_kg", "m_platform (true platform mass)");
    drawn(add("masses.m_arm", "kg", K::Mass, 3.696, "one upper arm"), DrawMode::Relative, "m_arm",
          kStreamMArm, "m_arm_kg", "m_arm (true upper-arm mass)");
    drawn(add("masses.m_elbow", "kg", K::Mass, 0.226, "the elbow pins of one arm (at B_i)"),
          DrawMode::Relative, "m_elbow", kStreamMElbow, "m_elbow_kg",
          "m_elbow (true elbow-pin mass)");
    drawn(add("masses.m_bar", "kg", K::Mass, 0.525, "one bar of a forearm pair"),
          DrawMode::Relative, "m_bar", kStreamMBar, "m_bar_kg", "m_bar (true forearm-bar mass)");
    add("arm.com_distance", "m", K::Geometry, 0.2463,
        "upper arm's centre of mass from the motor axis, along the arm");
    ParameterSpec* arm_inertia =
        add("arm.inertia", "kg m^2", K::Inertia, 0.0654,
            "upper arm's centroidal inertia about the axis parallel to the motor axis");
    arm_inertia->scales_with = "masses.m_arm";
    drawn(arm_inertia, DrawMode::Relative, "arm_inertia", kStreamArmInertia, "arm_inertia_kg_m2",
          "upper-arm inertia (after scaling with m_arm)");
    ParameterSpec* ratio =
        add("drive.gear_ratio", "", K::Geometry, 55.0, "gearbox ratio (motor turns per arm turn)");
    ratio->upper = 1e3, ratio->range_reason = "a gearbox of at most 1000:1";
    add("drive.gearbox_inertia", "kg m^2", K::Inertia, 2.07e-4, "gearbox inertia, motor side");
    add("drive.motor_inertia", "kg m^2", K::Inertia, 0.0, "motor rotor inertia");
    drawn(add("prototype.forearm_com_fraction", "", K::Fraction, 0.5,
              "c, a bar's centre of mass at B_i + c (C_i - B_i)"),
          DrawMode::Absolute, "forearm_com_fraction", kStreamForearmCom, "forearm_com_fraction",
          "forearm centre of mass c");
    ParameterSpec* bar_inertia = add("prototype.bar_inertia", "kg m^2", K::Inertia, 0.0430,
                                     "one bar's centroidal inertia about a transverse axis");
    bar_inertia->scales_with = "masses.m_bar";
    drawn(bar_inertia, DrawMode::Relative, "bar_inertia", kStreamBarInertia, "bar_inertia_kg_m2",
          "forearm-bar inertia (after scaling with m_bar)");
    add("prototype.bar_axial_inertia", "kg m^2", K::Inertia, 5.2e-5,
        "one bar's inertia about its own axis (Simbody only: the bars do not spin)");
    add("model.mass_factor_w", "", K::Model, 0.5,
        "w, the share of a forearm pair's mass lumped at the platform joint C_i");
    return std::shared_ptr<const ParameterSpecs>(std::move(s));
  }();
  return specs;
}

MachinePtr make(const ParameterSet& values) { return std::make_shared<DeltaMachine>(values); }

DeltaMachine::DeltaMachine(const ParameterSet& values)
    : KinematicMachine(values), geom_(checked_geometry(parts_of(values))), joints_(3) {
  const Parts parts = parts_of(values);
  proto_ = parts.prototype;
  model_ = parts.model;
  check_parameter_ranges(parameters());
  // Bodies whose masses differ by more than 1e4 make the models' matrices ill-conditioned.
  const Masses& ms = geom_.params().masses;
  check_mass_ratio({{"masses.m_platform", ms.m_platform},
                    {"masses.m_arm", ms.m_arm},
                    {"masses.m_elbow", ms.m_elbow},
                    {"masses.m_bar", ms.m_bar}});
  const MachineParams& m = geom_.params();
  for (int i = 0; i < 3; ++i)
    joints_[i] =
        JointInfo{std::string(1, 'q') + std::to_string(i + 1), "rad", "N m", m.q_min, m.q_max};
}

MachinePtr DeltaMachine::with_parameters(const ParameterSet& p) const {
  return std::make_shared<DeltaMachine>(p);
}

// Bars as two point masses, w m_bar at C_i and (1 - w) m_bar at B_i: c = w, I = w (1 - w) m_bar
// l2^2, axial 0 (RigidBodyModel::point_mass_bars).
MachinePtr DeltaMachine::with_lumped_prototype() const {
  const RigidBodyModel lumped = RigidBodyModel::point_mass_bars(
      model_.mass_factor_w, geom_.params().masses.m_bar, geom_.l2());
  ParameterSet p = parameters();
  p.set("prototype.forearm_com_fraction", lumped.forearm_com_fraction);
  p.set("prototype.bar_inertia", lumped.bar_inertia);
  p.set("prototype.bar_axial_inertia", lumped.bar_axial_inertia);
  return with_parameters(p);
}

double DeltaMachine::moving_mass(const ParameterSet& p, double payload_kg) const {
  return p["masses.m_platform"] + payload_kg +
         3.0 * (p["masses.m_arm"] + p["masses.m_elbow"] + 2.0 * p["masses.m_bar"]);
}

const std::vector<PassiveRateInfo>& DeltaMachine::passive_rates() const {
  static const std::vector<PassiveRateInfo> rates = [] {
    std::vector<PassiveRateInfo> r;
    const char* axes[3] = {"_wx", "_wy", "_wz"};
    for (const char* kind : {"E", "P"})
      for (int i = 1; i <= 3; ++i) {
        const std::string joint = kind + std::to_string(i);
        for (const char* axis : axes) r.push_back({joint + axis, "rad/s", joint});
      }
    return r;
  }();
  return rates;
}

// Each bar turns at w_f = u_i x (v_C - v_B) / l2 (zero spin), v_B = l1 t_i J_i x_dot, v_C = x_dot.
// Elbow E_i: w_f relative to the upper arm (angular velocity q_dot_i a_i); platform joint P_i:
// w_f relative to the platform, which does not rotate. Components in the base frame.
void DeltaMachine::passive_jacobian(const KinematicState& ks, PassiveJacobian& Jp) const {
  const State& s = state(ks);
  Jp.resize(18, 3);
  for (int i = 0; i < 3; ++i) {
    const Mat3 JB = (geom_.l1() * s.t[i]) * s.Jf.row(i);
    Mat3 Su;
    const Vec3& u = s.u[i];
    Su << 0.0, -u.z(), u.y(), u.z(), 0.0, -u.x(), -u.y(), u.x(), 0.0;
    const Mat3 Jw = Su * (Mat3::Identity() - JB) / geom_.l2();
    Jp.block<3, 3>(3 * i, 0) = Jw - geom_.a(i) * s.Jf.row(i);
    Jp.block<3, 3>(9 + 3 * i, 0) = Jw;
  }
}

std::unique_ptr<Trajectory> DeltaMachine::default_trajectory() const {
  return std::make_unique<DeltaD1Trajectory>();
}

MassDistributionInfo DeltaMachine::mass_distribution() const {
  const double c = proto_.forearm_com_fraction, l2 = geom_.l2();
  MassDistributionInfo info;
  info.parameter = "prototype.forearm_com_fraction";
  info.key = "forearm_com_fraction";
  info.prototype = {{"forearm_com_fraction", c},
                    {"bar_inertia_kg_m2", proto_.bar_inertia},
                    {"bar_inertia_of_two_point_masses_at_c_kg_m2",
                     c * (1 - c) * geom_.params().masses.m_bar * l2 * l2}};
  info.kept = {{"bar_inertia_kg_m2", proto_.bar_inertia}};
  info.method =
      "bisection on the prototype's forearm_com_fraction c in [0, 1] (measured from the elbow), "
      "the bars' centroidal inertia kept; each step a full NLopt search for w*";
  return info;
}

void DeltaMachine::task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                                       TaskSpaceDynamics& out) const {
  delta::task_space_dynamics(geom_, model_, state(s), xdot, out);
}

void DeltaMachine::regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                             const TaskVector& v, Regressor& Y) const {
  Y = delta::regressor(geom_, state(s), xdot, a, v);
}

ParamVector DeltaMachine::theta() const { return delta::theta(geom_.params(), model_); }

std::vector<std::string> DeltaMachine::theta_names() const {
  return {"m_bar_p", "I_bar_a", "K_bar_a"};
}

JointVector DeltaMachine::per_leg_inverse_dynamics(const KinematicState& s, const TaskVector& xdot,
                                                   const TaskVector& xddot,
                                                   const JointVector& w) const {
  return delta::per_leg_inverse_dynamics(geom_, w, state(s), xdot, xddot);
}

void DeltaMachine::prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                                      RigidBodyDynamics& out) const {
  rigid_body_dynamics(geom_, proto_, state(s), xdot, out);
}

double DeltaMachine::kinetic_energy(const KinematicState& s, const TaskVector& xdot) const {
  return delta::kinetic_energy(geom_, proto_, state(s), xdot);
}

double DeltaMachine::potential_energy(const KinematicState& s) const {
  return delta::potential_energy(geom_, proto_, state(s));
}

std::vector<std::string> DeltaMachine::prototype_base_names() const {
  return {"m_platform + 3 c m_f", "I_a(c)", "K_a(c)", "Delta I_f"};
}

ParamVector DeltaMachine::prototype_base_theta() const {
  return base_parameters(geom_.params(), proto_);
}

void DeltaMachine::prototype_regressor(const KinematicState& s, const TaskVector& xdot,
                                       const TaskVector& xddot, Regressor& Y) const {
  Y = base_regressor(geom_, state(s), xdot, xddot);
}

ParamVector DeltaMachine::lumped_in_base(const ParamVector& theta) const {
  if (theta.size() != 3) throw Error("delta: the simplified model has 3 parameters");
  return Eigen::Vector4d(theta(0), theta(1), theta(2), 0.0);
}

// c from the platform's share, c = (theta_b[0] - m_platform) / (3 m_f), the masses known.
BaseParameterBounds DeltaMachine::prototype_base_bounds() const {
  BaseParameterBounds b;
  b.positive = {0, 1, 2};
  const Masses& m = geom_.params().masses;
  b.fraction_gradient = Eigen::Vector4d(1.0 / (3.0 * m.m_pair()), 0.0, 0.0, 0.0);
  b.fraction_offset = -m.m_platform / (3.0 * m.m_pair());
  b.fraction_name = "forearm_com_fraction";
  b.inertia_excess = 3;
  b.link_mass = m.m_pair();
  b.link_length = geom_.l2();
  return b;
}

}  // namespace pkmlab::delta
