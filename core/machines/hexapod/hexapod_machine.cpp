#include "core/machines/hexapod/hexapod_machine.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/machines/hexapod/base_parameters.hpp"
#include "core/machines/hexapod/h1.hpp"
#include "core/parameter_ranges.hpp"
#include "core/random_streams.hpp"

namespace pkmlab::hexapod {

namespace {

// Stream purposes of the drawable parameters (Monte Carlo): core/random_streams.hpp.
constexpr std::uint64_t kStreamMPlatform = random_stream("hexapod.masses.m_platform"),
                        kStreamMCylinder = random_stream("hexapod.masses.m_cylinder"),
                        kStreamMRod = random_stream("hexapod.masses.m_rod"),
                        kStreamIxx = random_stream("hexapod.inertia.platform_ixx"),
                        kStreamIyy = random_stream("hexapod.inertia.platform_iyy"),
                        kStreamIzz = random_stream("hexapod.inertia.platform_izz"),
                        kStreamCylinderCom = random_stream("hexapod.prototype.cylinder_com"),
                        kStreamCylinderInertia =
                            random_stream("hexapod.prototype.cylinder_inertia"),
                        kStreamRodCom = random_stream("hexapod.prototype.rod_com"),
                        kStreamRodInertia = random_stream("hexapod.prototype.rod_inertia");

constexpr double kDeg = kPi / 180.0;

struct Parts {
  MachineParams machine;
  RigidBodyModel prototype;
  SimplifiedModel model;
};

Parts parts_of(const ParameterSet& p) {
  Parts out;
  MachineParams& m = out.machine;
  m.r_b = p["machine.r_b"];
  m.r_p = p["machine.r_p"];
  m.beta_b = p["machine.beta_b_deg"] * kDeg;
  m.beta_p = p["machine.beta_p_deg"] * kDeg;
  m.home_z = p["machine.home_z"];
  m.L_min = p["machine.L_min"];
  m.L_max = p["machine.L_max"];
  m.cone_max = p["machine.cone_max_deg"] * kDeg;
  m.min_clearance = p["machine.min_clearance"];
  m.g = p["machine.g"];
  m.masses.m_platform = p["masses.m_platform"];
  m.masses.m_cylinder = p["masses.m_cylinder"];
  m.masses.m_rod = p["masses.m_rod"];
  m.platform_inertia =
      Vec3(p["inertia.platform_ixx"], p["inertia.platform_iyy"], p["inertia.platform_izz"]);
  RigidBodyModel& r = out.prototype;
  r.cylinder_com = p["prototype.cylinder_com"];
  r.cylinder_inertia = p["prototype.cylinder_inertia"];
  r.cylinder_axial_inertia = p["prototype.cylinder_axial_inertia"];
  r.rod_com = p["prototype.rod_com"];
  r.rod_inertia = p["prototype.rod_inertia"];
  r.rod_axial_inertia = p["prototype.rod_axial_inertia"];
  out.model.mass_factor_w = p["model.mass_factor_w"];
  return out;
}

Geometry checked_geometry(const Parts& parts) {
  Geometry g = Geometry::make(parts.machine);
  parts.prototype.validate();
  parts.model.validate();
  return g;
}

Vec6 vec6(const TaskVector& v) { return as_dim<6>(v); }

// The least distance between the segments [p1, q1] and [p2, q2] (closest points by the
// clamped parameters of the two lines; Ericson, Real-Time Collision Detection, 5.1.9).
double segment_distance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r), c = d1.dot(r),
               b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 1e-18 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return (p1 + s * d1 - (p2 + t * d2)).norm();
}

[[noreturn, gnu::cold]] void throw_passive_limit(const Machine& m, const std::string& what,
                                                 const TaskPose& x) {
  throw KinematicsError(KinematicsError::Kind::JointLimit, what + " (at " + m.pose_text(x) + ")");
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
    // (add() returns a pointer into the vector: use it before the next add.)
    const auto angle = [](ParameterSpec* q, double upper, const char* reason) {
      q->lower = 0.0, q->upper = upper, q->lower_open = true;
      q->range_reason = reason;
    };
    const auto closed_at_zero = [](ParameterSpec* q) { q->lower_open = false; };
    add("machine.r_b", "m", K::Geometry, 0.120, "base joints' circle radius");
    add("machine.r_p", "m", K::Geometry, 0.095, "platform joints' circle radius");
    angle(add("machine.beta_b_deg", "deg", K::Geometry, 20.0,
              "half the angle between the two base joints of a pair"),
          60.0, "the three pairs apart");
    angle(add("machine.beta_p_deg", "deg", K::Geometry, 20.0,
              "half the angle between the two platform joints of a pair"),
          60.0, "the three pairs apart");
    add("machine.home_z", "m", K::Geometry, 0.39, "home: the platform centre's height (R = I)");
    add("machine.L_min", "m", K::Geometry, 0.34, "the legs' shortest length");
    add("machine.L_max", "m", K::Geometry, 0.46, "the legs' longest length");
    angle(add("machine.cone_max_deg", "deg", K::Geometry, 45.0,
              "a spherical joint's largest angle off its axis (the base's or platform's normal)"),
          90.0, "a cone about the joint's axis");
    closed_at_zero(add("machine.min_clearance", "m", K::Geometry, 0.03,
                       "the least distance between two legs' axes (a leg's diameter)"));
    add("machine.g", "m/s^2", K::Gravity, 9.81, "gravity");
    drawn(add("masses.m_platform", "kg", K::Mass, 8.08, "platform"), DrawMode::Relative,
          "m_platform", kStreamMPlatform, "m_platform_kg", "m_platform (true platform mass)");
    drawn(add("masses.m_cylinder", "kg", K::Mass, 2.991, "one leg's cylinder"), DrawMode::Relative,
          "m_cylinder", kStreamMCylinder, "m_cylinder_kg", "m_cylinder (true cylinder mass)");
    drawn(add("masses.m_rod", "kg", K::Mass, 0.553, "one leg's piston rod"), DrawMode::Relative,
          "m_rod", kStreamMRod, "m_rod_kg", "m_rod (true piston-rod mass)");
    const char* axes[3] = {"ixx", "iyy", "izz"};
    const double moments[3] = {0.0772, 0.0772, 0.1194};
    const std::uint64_t streams[3] = {kStreamIxx, kStreamIyy, kStreamIzz};
    for (int k = 0; k < 3; ++k) {
      ParameterSpec* I =
          add(std::string("inertia.platform_") + axes[k], "kg m^2", K::Inertia, moments[k],
              std::string("platform's principal moment about O, platform axis ") + "xyz"[k]);
      I->scales_with = "masses.m_platform";
      drawn(I, DrawMode::Relative, std::string("platform_") + axes[k], streams[k],
            std::string("platform_") + axes[k] + "_kg_m2",
            std::string("platform ") + axes[k] + " (after scaling with m_platform)");
    }
    ParameterSpec* ccom = add("prototype.cylinder_com", "m", K::Geometry, 0.1658,
                              "the cylinder's centre of mass from the base joint B_i");
    closed_at_zero(ccom);
    drawn(ccom, DrawMode::Relative, "cylinder_com", kStreamCylinderCom, "cylinder_com_m",
          "cylinder centre of mass");
    ParameterSpec* ci = add("prototype.cylinder_inertia", "kg m^2", K::Inertia, 0.02483,
                            "the cylinder's centroidal inertia about a transverse axis");
    ci->scales_with = "masses.m_cylinder";
    drawn(ci, DrawMode::Relative, "cylinder_inertia", kStreamCylinderInertia,
          "cylinder_inertia_kg_m2", "cylinder inertia (after scaling with m_cylinder)");
    ParameterSpec* cai = add("prototype.cylinder_axial_inertia", "kg m^2", K::Inertia, 0.003206,
                             "the cylinder's inertia about the leg's axis (the legs do not spin)");
    cai->scales_with = "masses.m_cylinder";
    ParameterSpec* rcom = add("prototype.rod_com", "m", K::Geometry, 0.1601,
                              "the piston rod's centre of mass from the platform joint P_i");
    closed_at_zero(rcom);
    drawn(rcom, DrawMode::Relative, "rod_com", kStreamRodCom, "rod_com_m",
          "piston-rod centre of mass");
    ParameterSpec* ri = add("prototype.rod_inertia", "kg m^2", K::Inertia, 0.002748,
                            "the piston rod's centroidal inertia about a transverse axis");
    ri->scales_with = "masses.m_rod";
    drawn(ri, DrawMode::Relative, "rod_inertia", kStreamRodInertia, "rod_inertia_kg_m2",
          "piston-rod inertia (after scaling with m_rod)");
    ParameterSpec* rai = add("prototype.rod_axial_inertia", "kg m^2", K::Inertia, 0.0001765,
                             "the piston rod's inertia about the leg's axis (no spin)");
    rai->scales_with = "masses.m_rod";
    add("model.mass_factor_w", "", K::Model, 0.5,
        "w, the share of a leg's mass lumped at its platform joint P_i");
    return std::shared_ptr<const ParameterSpecs>(std::move(s));
  }();
  return specs;
}

MachinePtr make(const ParameterSet& values) { return std::make_shared<HexapodMachine>(values); }

HexapodMachine::HexapodMachine(const ParameterSet& values)
    : Machine(values), geom_(checked_geometry(parts_of(values))) {
  const Parts parts = parts_of(values);
  proto_ = parts.prototype;
  model_ = parts.model;
  check_parameter_ranges(parameters());
  const Masses& ms = geom_.params().masses;
  check_mass_ratio({{"masses.m_platform", ms.m_platform},
                    {"masses.m_cylinder", ms.m_cylinder},
                    {"masses.m_rod", ms.m_rod}});
  for (int i = 0; i < 6; ++i)
    joints_[i] = JointInfo{std::string(1, 'L') + std::to_string(i + 1), "m", "N",
                           geom_.params().L_min, geom_.params().L_max};
}

MachinePtr HexapodMachine::with_parameters(const ParameterSet& p) const {
  return std::make_shared<HexapodMachine>(p);
}

// Each leg as two point masses: the rod a point mass w m_leg at P_i (centre of mass there, no
// inertia), the cylinder (1 - w) m_leg at B_i; m_leg, and so the simplified model, unchanged.
MachinePtr HexapodMachine::with_lumped_prototype() const {
  const double w = model_.mass_factor_w, ml = geom_.params().masses.m_leg();
  ParameterSet p = parameters();
  p.set("masses.m_rod", w * ml);
  p.set("masses.m_cylinder", (1.0 - w) * ml);
  for (const char* name :
       {"prototype.cylinder_com", "prototype.cylinder_inertia", "prototype.cylinder_axial_inertia",
        "prototype.rod_com", "prototype.rod_inertia", "prototype.rod_axial_inertia"})
    p.set(name, 0.0);
  return with_parameters(p);
}

double HexapodMachine::moving_mass(const ParameterSet& p, double payload_kg) const {
  return p["masses.m_platform"] + payload_kg + 6.0 * (p["masses.m_cylinder"] + p["masses.m_rod"]);
}

TaskPose HexapodMachine::home() const {
  return pose_of(Vec3(0.0, 0.0, geom_.params().home_z), Mat3::Identity());
}

const TaskSpace& HexapodMachine::task_space() const {
  static const TaskSpace space = TaskSpace::r3_so3();
  return space;
}

void HexapodMachine::kinematics(const TaskPose& p, KinematicState& s,
                                const SingularityLimits& limits) const {
  compute_kinematics(geom_, p, state(s), limits);
}

JointVector HexapodMachine::inverse_kinematics(const TaskPose& p) const {
  return hexapod::inverse_kinematics(geom_, p);
}

FkResult HexapodMachine::forward_kinematics(const JointVector& q, const TaskPose& guess,
                                            const FkOptions& options) const {
  return hexapod::forward_kinematics(geom_, as_dim<6>(q), guess, options);
}

void HexapodMachine::check_joint_limits(const KinematicState& ks) const {
  Machine::check_joint_limits(ks);
  const State& s = state(ks);
  const MachineParams& m = geom_.params();
  const double cos_max = std::cos(m.cone_max);
  const Vec3 normal = s.R.col(2);
  for (int i = 0; i < 6; ++i) {
    const double cb = s.n[i].z(), cp = s.n[i].dot(normal);
    if (!(cb >= cos_max) || !(cp >= cos_max)) {
      const bool base = !(cb >= cos_max);
      const double angle = std::acos(std::clamp(base ? cb : cp, -1.0, 1.0)) / kDeg;
      throw_passive_limit(*this,
                          std::string("spherical joint ") + (base ? "B" : "P") +
                              std::to_string(i + 1) + " at " + ParameterError::format_value(angle) +
                              " deg off its axis lies outside its cone of " +
                              ParameterError::format_value(m.cone_max / kDeg) + " deg",
                          s.p);
    }
  }
  if (m.min_clearance <= 0.0) return;
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      const double d = segment_distance(geom_.B(i), s.pos + s.r[i], geom_.B(j), s.pos + s.r[j]);
      if (!(d >= m.min_clearance))
        throw_passive_limit(*this,
                            "legs " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                " come " + ParameterError::format_value(d) +
                                " m close, nearer than machine.min_clearance = " +
                                ParameterError::format_value(m.min_clearance) + " m",
                            s.p);
    }
}

JointVector HexapodMachine::jdot_times_xdot(const KinematicState& s, const TaskVector& xdot) const {
  return hexapod::jdot_times_xdot(geom_, state(s), vec6(xdot));
}

Jacobian HexapodMachine::jdot(const KinematicState& s, const TaskVector& xdot) const {
  return hexapod::jdot(geom_, state(s), vec6(xdot));
}

SingularityMeasures HexapodMachine::singularity_measures(const KinematicState& s) const {
  return hexapod::singularity_measures(geom_, state(s));
}

const std::vector<PassiveRateInfo>& HexapodMachine::passive_rates() const {
  static const std::vector<PassiveRateInfo> rates = [] {
    std::vector<PassiveRateInfo> r;
    for (const char* kind : {"B", "P"})
      for (int i = 1; i <= 6; ++i) {
        const std::string joint = kind + std::to_string(i);
        for (const char* axis : {"_wx", "_wy", "_wz"}) r.push_back({joint + axis, "rad/s", joint});
      }
    return r;
  }();
  return rates;
}

// The leg turns at w_l = n x n_dot = (1/L) [n]x [I, -[r]x] x_dot (no spin). Base joint B_i: w_l
// relative to the base; platform joint P_i: w_l - omega, relative to the platform. World frame.
void HexapodMachine::passive_jacobian(const KinematicState& ks, PassiveJacobian& Jp) const {
  const State& s = state(ks);
  Jp.resize(36, 6);
  for (int i = 0; i < 6; ++i) {
    const Mat3 N = skew(s.n[i]), Rr = skew(s.r[i]);
    const double invL = 1.0 / s.qf(i);
    Jp.block<3, 3>(3 * i, 0) = invL * N;
    Jp.block<3, 3>(3 * i, 3) = -invL * N * Rr;
    Jp.block<3, 3>(18 + 3 * i, 0) = invL * N;
    Jp.block<3, 3>(18 + 3 * i, 3) = -invL * N * Rr - Mat3::Identity();
  }
}

std::unique_ptr<Trajectory> HexapodMachine::default_trajectory() const {
  return std::make_unique<HexapodH1Trajectory>();
}

MassDistributionInfo HexapodMachine::mass_distribution() const {
  MassDistributionInfo info;
  info.parameter = "prototype.rod_com";
  info.key = "rod_com_m";
  info.prototype = {{"rod_com_m", proto_.rod_com},
                    {"cylinder_com_m", proto_.cylinder_com},
                    {"rod_inertia_kg_m2", proto_.rod_inertia},
                    {"cylinder_inertia_kg_m2", proto_.cylinder_inertia}};
  info.kept = {{"cylinder_com_m", proto_.cylinder_com},
               {"rod_inertia_kg_m2", proto_.rod_inertia},
               {"cylinder_inertia_kg_m2", proto_.cylinder_inertia}};
  info.method =
      "bisection on the prototype's rod_com (the piston rod's centre of mass from P_i, m), the "
      "cylinder and both inertias kept; each step a full NLopt search for w*";
  info.single_link = false;
  return info;
}

void HexapodMachine::task_space_dynamics(const KinematicState& s, const TaskVector& xdot,
                                         TaskSpaceDynamics& out) const {
  hexapod::task_space_dynamics(geom_, model_, state(s), vec6(xdot), out);
}

void HexapodMachine::regressor(const KinematicState& s, const TaskVector& xdot, const TaskVector& a,
                               const TaskVector& v, Regressor& Y) const {
  Y = hexapod::regressor(geom_, state(s), vec6(xdot), vec6(a), vec6(v));
}

ParamVector HexapodMachine::theta() const { return hexapod::theta(geom_.params(), model_); }

std::vector<std::string> HexapodMachine::theta_names() const {
  return {"m_bar", "I_bar_x", "I_bar_y", "I_bar_z"};
}

JointVector HexapodMachine::per_leg_inverse_dynamics(const KinematicState& s,
                                                     const TaskVector& xdot,
                                                     const TaskVector& xddot,
                                                     const JointVector& w) const {
  return hexapod::per_leg_inverse_dynamics(geom_, vec6(w), state(s), vec6(xdot), vec6(xddot));
}

void HexapodMachine::prototype_dynamics(const KinematicState& s, const TaskVector& xdot,
                                        RigidBodyDynamics& out) const {
  rigid_body_dynamics(geom_, proto_, state(s), vec6(xdot), out);
}

double HexapodMachine::kinetic_energy(const KinematicState& s, const TaskVector& xdot) const {
  return hexapod::kinetic_energy(geom_, proto_, state(s), vec6(xdot));
}

double HexapodMachine::potential_energy(const KinematicState& s) const {
  return hexapod::potential_energy(geom_, proto_, state(s));
}

std::vector<std::string> HexapodMachine::prototype_base_names() const {
  return {"m_platform + 6 m_rod",
          "I_xx + 3 m_rod r_p^2",
          "I_yy + 3 m_rod r_p^2",
          "I_zz + 6 m_rod r_p^2",
          "J_l",
          "m_rod c_rod",
          "m_cyl c_cyl"};
}

ParamVector HexapodMachine::prototype_base_theta() const {
  return base_parameters(geom_.params(), LegBodies{proto_.cylinder_com, proto_.cylinder_inertia,
                                                   proto_.rod_com, proto_.rod_inertia});
}

void HexapodMachine::prototype_regressor(const KinematicState& s, const TaskVector& xdot,
                                         const TaskVector& xddot, Regressor& Y) const {
  Y = base_regressor(geom_, state(s), vec6(xdot), vec6(xddot));
}

ParamVector HexapodMachine::lumped_in_base(const ParamVector& th) const {
  if (th.size() != 4) throw Error("hexapod: the simplified model has 4 parameters");
  ParamVector b = ParamVector::Zero(kBaseParameters);
  b.head<4>() = th.head<4>();
  return b;
}

// theta_b = [m_platform + 6 m_rod, I_xx + 3 m_rod r_p^2, I_yy + 3 m_rod r_p^2,
// I_zz + 6 m_rod r_p^2, J_l, m_rod c_rod, m_cyl c_cyl] with the catalogue masses m_rod, m_cyl
// known (as the Delta's bounds know its masses): the masses and inertias positive, the first
// moments >= 0 (a centre of mass on the leg's own side of its joint), both centres of mass within
// the shortest leg (c = theta / m <= L_min), J_l at least what the two centres of mass alone give
// (J_l - m_cyl c_cyl^2 - m_rod c_rod^2 = I_cyl + I_rod >= 0, the bodies' centroidal inertias;
// quadratic in theta, linearised at the estimate for its deviation as the Delta's Delta I bound
// is), and the principal moments of the platform with the legs' point masses at P_i, one rigid
// body, obeying the triangle inequalities (theta_b[1..3], the I_bar of the lumped model).
BaseParameterBounds HexapodMachine::prototype_base_bounds() const {
  BaseParameterBounds b;
  b.positive = {0, 1, 2, 3, 4};
  const Masses& m = geom_.params().masses;
  const double L = geom_.params().L_min;
  const auto unit = [](int k) { return ParamVector(ParamVector::Unit(kBaseParameters, k)); };
  const auto bound = [&](std::string name, ParamVector g, double g0,
                         ParamVector q = ParamVector()) {
    b.bounds.push_back({std::move(name), std::move(g), g0, std::move(q)});
  };
  bound("m_rod c_rod >= 0", unit(5), 0.0);
  bound("m_cyl c_cyl >= 0", unit(6), 0.0);
  bound("L_min - c_rod >= 0", ParamVector(-unit(5) / m.m_rod), L);
  bound("L_min - c_cyl >= 0", ParamVector(-unit(6) / m.m_cylinder), L);
  bound("J_l - m_cyl c_cyl^2 - m_rod c_rod^2 >= 0", unit(4), 0.0,
        ParamVector(-unit(5) / m.m_rod - unit(6) / m.m_cylinder));
  bound("I_bar_x + I_bar_y - I_bar_z >= 0", ParamVector(unit(1) + unit(2) - unit(3)), 0.0);
  bound("I_bar_y + I_bar_z - I_bar_x >= 0", ParamVector(unit(2) + unit(3) - unit(1)), 0.0);
  bound("I_bar_z + I_bar_x - I_bar_y >= 0", ParamVector(unit(3) + unit(1) - unit(2)), 0.0);
  return b;
}

}  // namespace pkmlab::hexapod
