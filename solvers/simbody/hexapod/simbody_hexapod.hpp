// The Gough-Stewart platform (hexapod) on Simbody 3.7 (solvers/simbody/simbody_model.hpp). The
// multibody model (ground = the base frame, z up, gravity -g e_z):
//   platform  a Free mobilizer on ground: its frame at O, q = (the quaternion of R, p),
//             u = (omega, p_dot) in the world frame; mass m_platform at O, principal moments
//             platform_inertia in its frame;
//   cylinder  leg i's outer body on a Ball mobilizer at B_i (its frame's x axis along the leg),
//             mass m_cylinder, centre of mass cylinder_com along the axis from B_i, centroidal
//             inertia cylinder_inertia about the transverse axes and cylinder_axial_inertia about
//             the axis;
//   rod       the piston rod on a Slider along the cylinder's x axis (q = L_i: the rod's frame at
//             the platform joint P_i^w = B_i + L_i n_i; the actuator's force f_i acts on it as a
//             mobility force, power f_i L_i_dot), mass m_rod, centre of mass rod_com from P_i^w
//             towards the base, rod_inertia transverse and rod_axial_inertia axial;
//   joints    each rod closed to the platform at P_i by a Ball constraint.
// 30 mobilities, 18 constraint equations: 12 degrees of freedom, the platform's 6 and each leg's
// free spin about its own axis. The legs are axisymmetric and carry forces only through points on
// their axis, so no torque acts about it and a spin started at zero stays zero
// (integrate_watching_spin shows it); the axial inertias keep the mass matrix regular about the
// spins. Every state is set with zero spin, as our prototype assumes: each leg's orientation the
// minimal rotation from e_x to n_i, its angular velocity n_i x n_i_dot. Assembled at home at
// construction (the sliders locked at IK(home), the platform started off home).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/machines/hexapod/hexapod_machine.hpp"
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab::hexapod {

struct SimbodyLegSpinRun {
  SimbodyRun run;
  double max_leg_spin = 0;  // max over samples and legs of |w_leg . leg axis| (rad/s)
};

class SimbodyHexapod final : public SimbodyMachineModel {
 public:
  // Builds, realises and assembles the system at home. Throws ParameterError for bad options and
  // Error when the assembly misses the tolerance or Simbody refuses the model. Where the
  // prototype's legs have no axial inertia (the lumped prototype), each leg body gets
  // m r^2 / 2 with r = options.leg_radius (and a transverse inertia of at least half that, as a
  // rigid body must): a leg of zero axial inertia would leave Simbody's mass matrix singular.
  explicit SimbodyHexapod(std::shared_ptr<const HexapodMachine> machine,
                          const SimbodyModelOptions& options = {});
  std::string description() const override;
  // integrate(), also measuring the legs' spin about their own axes at every sample.
  SimbodyLegSpinRun integrate_watching_spin(const TaskPose& x0, const TaskVector& xdot0,
                                            const SliderForceSchedule& forces,
                                            const std::vector<double>& times,
                                            const SimbodyIntegratorOptions& options = {}) const;
};

// The registry's factory (a hexapod machine, else Error).
std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options);

}  // namespace pkmlab::hexapod
