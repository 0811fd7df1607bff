// The 3-PRC machine on Simbody (see simbody_prc3.hpp): its bodies, constraints, assembly and
// state mapping; the rest is SimbodyMachineModel's (simbody_machine.cpp). With the other
// machines' Simbody models, the only translation units of pkmlab that include Simbody's headers.
#include "solvers/simbody/prc3/simbody_prc3.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "solvers/simbody/simbody_machine.hpp"  // Simbody, without NDEBUG

namespace pkmlab::prc3 {

namespace {

using simbody_common::from_simtk;
using simbody_common::max_abs;
using simbody_common::to_simtk;

struct Prc3System final : SimbodyMachineModel::System {
  Geometry geom;
  RigidBodyModel model;
  std::array<SimTK::MobilizedBody::Slider, 3> slider;
  std::array<SimTK::MobilizedBody::Pin, 3> leg;
  std::array<SimTK::Constraint::PointOnLine, 3> c_joint;
  // The leg's angle theta_i about s_i0 is measured from its direction at home:
  // l_i0 = cos(theta) e1_i + sin(theta) e2_i, with e1_i = l_i0(home), e2_i = s_i0 x e1_i.
  std::array<Vec3, 3> e1, e2;

  Prc3System(const Geometry& g, const RigidBodyModel& m, const SimbodyModelOptions& o)
      : System("Simbody prototype", o), geom(g), model(m) {}
  void add_bodies() override;
  void assemble_at_home() override;
  void set_state(SimTK::State& st, const KinematicState& s, const TaskVector& xdot) const override;
};

void Prc3System::add_bodies() {
  const double l = geom.l();
  const Masses& m = model.masses;
  SimTK::Force::UniformGravity(forces, matter, SimTK::Vec3(0, -model.g, 0));

  // Platform: a disc of radius b; its inertia does not enter (it only translates).
  const SimTK::Body::Rigid platform_body(SimTK::MassProperties(
      m.m_p, SimTK::Vec3(0), m.m_p * SimTK::UnitInertia::cylinderAlongY(geom.b(), 0.01)));
  platform = SimTK::MobilizedBody::Translation(matter.updGround(), SimTK::Transform(),
                                               platform_body, SimTK::Transform());

  // Slider: a small block (it only translates). Leg: a rod from its pin at C_i (body origin)
  // along the body's x axis to B_i at (l, 0, 0); centre of mass at (c l, 0, 0); centroidal
  // inertia I_l about the transverse axes (s_i0 is one of them) and a small axial inertia.
  const SimTK::Body::Rigid slider_body(SimTK::MassProperties(
      m.m_s, SimTK::Vec3(0), m.m_s * SimTK::UnitInertia::brick(0.02, 0.02, 0.02)));
  const double I_l = model.leg_inertia;
  const double r = options.leg_radius;
  const double I_axial = std::min(0.5 * m.m_l * r * r, 2.0 * I_l);
  const SimTK::Vec3 com(model.leg_com_fraction * l, 0, 0);
  const SimTK::Inertia leg_inertia_about_pin =
      SimTK::Inertia(I_axial, I_l, I_l) + SimTK::Inertia(com, m.m_l);  // parallel axes
  const SimTK::Body::Rigid leg_body(SimTK::MassProperties(m.m_l, com, leg_inertia_about_pin));

  State home;
  compute_kinematics(geom, geom.home(), home);
  for (int i = 0; i < 3; ++i) {
    // Rail frame F at A_i: x along d_i0, z along s_i0 (d_i0 is normal to s_i0).
    const SimTK::Rotation R_rail(SimTK::UnitVec3(to_simtk(geom.d0(i))), SimTK::XAxis,
                                 to_simtk(geom.s0(i)), SimTK::ZAxis);
    slider[i] = SimTK::MobilizedBody::Slider(matter.updGround(),
                                             SimTK::Transform(R_rail, to_simtk(geom.A(i))),
                                             slider_body, SimTK::Transform());
    // Pin frame on the slider at C_i: z along s_i0, x along the leg at home (theta = 0 there).
    const Vec3 x_rail = from_simtk(R_rail.x()), y_rail = from_simtk(R_rail.y());
    const double theta_home = std::atan2(home.l0[i].dot(y_rail), home.l0[i].dot(x_rail));
    leg[i] = SimTK::MobilizedBody::Pin(
        slider[i], SimTK::Transform(SimTK::Rotation(theta_home, SimTK::ZAxis), SimTK::Vec3(0)),
        leg_body, SimTK::Transform());
    e1[i] = home.l0[i];
    e2[i] = geom.s0(i).cross(home.l0[i]);
    // C joint: B_i on the line through B'_i = p + b r_i along s_i0, both fixed in the platform.
    c_joint[i] = SimTK::Constraint::PointOnLine(platform, SimTK::UnitVec3(to_simtk(geom.s0(i))),
                                                to_simtk(geom.b() * geom.r(i)), leg[i],
                                                SimTK::Vec3(l, 0, 0));
    actuated[i] = slider[i];
  }
}

// Sliders locked at d = 0 (home by definition), the platform and the legs started off home:
// Simbody's Assembler must bring the platform to (0, h0, 0) and every leg to theta = 0.
void Prc3System::assemble_at_home() {
  SimTK::State st = fwd;
  const Vec3 start_offset(0.004, -0.006, 0.003);
  platform.setTranslation(st, to_simtk(geom.home() + start_offset));
  for (int i = 0; i < 3; ++i) {
    slider[i].setOneQ(st, 0, 0.0);
    leg[i].setOneQ(st, 0, 0.05 * (i + 1));
  }
  SimTK::Assembler assembler(system);
  assembler.setAccuracy(1e-14).setErrorTolerance(options.assembly_tolerance);
  for (int i = 0; i < 3; ++i) assembler.lockMobilizer(slider[i].getMobilizedBodyIndex());
  assembler.assemble(st);
  system.realize(st, SimTK::Stage::Position);
  assembly.constraint_error = max_abs(st.getQErr());
  const SimTK::Vector& q = st.getQ();
  assembly.platform_error = (Vec3(q[qp], q[qp + 1], q[qp + 2]) - geom.home()).norm();
  assembly.leg_angle_error = 0;
  for (int i = 0; i < 3; ++i)
    assembly.leg_angle_error = std::max(assembly.leg_angle_error, std::abs(leg[i].getOneQ(st, 0)));
  assembly.start_offset = start_offset.norm();
  if (!(assembly.constraint_error <= options.assembly_tolerance) ||
      !(assembly.platform_error <= options.assembly_tolerance) ||
      !(assembly.leg_angle_error <= options.assembly_tolerance / geom.l())) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "Simbody prototype: assembly at home missed the tolerance %.3g m: constraint "
                  "error %.3g m, platform %.3g m from home, leg angle error %.3g rad",
                  options.assembly_tolerance, assembly.constraint_error, assembly.platform_error,
                  assembly.leg_angle_error);
    throw Error(buf);
  }
}

void Prc3System::set_state(SimTK::State& st, const KinematicState& ks,
                           const TaskVector& velocity) const {
  const Vec3 xdot(velocity);
  const State& s = Prc3Machine::state(ks);
  const Vec3 qdot = mul(s.J, xdot);
  SimTK::Vector& q = st.updQ();
  for (int k = 0; k < 3; ++k) q[qp + k] = s.p(k);
  SimTK::Vector& u = st.updU();
  for (int k = 0; k < 3; ++k) u[up + k] = xdot(k);
  for (int i = 0; i < 3; ++i) {
    slider[i].setOneQ(st, 0, s.q(i));
    leg[i].setOneQ(st, 0, std::atan2(s.l0[i].dot(e2[i]), s.l0[i].dot(e1[i])));
    slider[i].setOneU(st, 0, qdot(i));
    // theta_dot = n_i^T (v_B - v_C) / l, v_B = P_i x_dot, v_C = d_dot_i d_i0 (docs/MODEL.md section
    // 4).
    leg[i].setOneU(st, 0, s.n[i].dot(geom.P(i) * xdot - qdot(i) * geom.d0(i)) / geom.l());
  }
}

}  // namespace

SimbodyPrc3::SimbodyPrc3(std::shared_ptr<const Prc3Machine> machine,
                         const SimbodyModelOptions& options)
    : SimbodyMachineModel(machine, [&] {
        if (!machine) throw Error("Simbody 3-PRC model: no machine (null)");
        return std::make_unique<Prc3System>(machine->geometry(), machine->prototype(), options);
      }()) {}

std::string SimbodyPrc3::description() const {
  return "the platform on a Translation mobilizer, each limb a Slider along its rail then the leg "
         "on a Pin about s_i0, and each C joint closed by a point-on-line constraint (the leg's "
         "lower end stays on the line through B'_i along s_i0); 9 mobilities less 6 constraint "
         "equations leave 3 degrees of freedom. Masses, the legs' centre of mass and their "
         "inertia about s_i0 come from the same configuration as our prototype (each leg a "
         "physical rod of small radius, as Simbody's inertia checks require).";
}

}  // namespace pkmlab::prc3

namespace pkmlab::prc3 {

std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options) {
  auto prc3 = std::dynamic_pointer_cast<const Prc3Machine>(machine);
  if (!prc3) throw Error("Simbody 3-PRC model: the machine is not a 3-PRC");
  return std::make_unique<SimbodyPrc3>(std::move(prc3), options);
}

}  // namespace pkmlab::prc3
