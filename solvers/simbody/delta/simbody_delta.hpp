// The Delta robot on Simbody 3.7 (solvers/simbody/simbody_model.hpp). The multibody model (ground
// = the base frame, z up, gravity -g e_z):
//   platform     a Translation mobilizer on ground: q = p, u = x_dot (it cannot rotate);
//   upper arm i  a Pin on ground about the motor axis a_i through A_i (q = q_i, zero with the arm
//                horizontal along e_i, positive down), its centre of mass d1 along the arm;
//   elbow pins   a point mass welded to the arm at B_i;
//   drive        a rotor on its own Pin about the motor axis (the gearbox's and motor's inertia,
//                motor side), geared to the arm by a CoordinateCoupler q_rotor = ratio q_i: the
//                reflected inertia ratio^2 J is Simbody's, not ours;
//   forearm pair two bars per arm, each on a Ball mobilizer at the arm's points B_i +- h a_i and
//                closed to the platform at C_i +- h a_i by a Ball constraint (the parallelogram;
//                its half-width h does not enter the dynamics).
// 27 mobilities, 21 constraint equations of which 3 are redundant (a pair's two bars impose the
// same distance |C_i - B_i| = l2 on (p, q_i) when the platform cannot rotate): 9 degrees of
// freedom, the platform's 3 and each bar's free spin about its own axis. The bars are
// axisymmetric and carry forces only through points on their axis, so no torque acts about it and
// a spin started at zero stays zero (integrate_watching_spin shows it); every state is set with
// zero spin, as our prototype assumes. Assembled at home at construction (arms locked at IK(home)).
#pragma once

#include <memory>

#include "core/machines/delta/delta_machine.hpp"
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab::delta {

// The Delta's own options. SimbodyModelOptions::leg_radius gives the bars' axial inertia
// m_bar r^2 / 2 (capped at twice the transverse one) where prototype.bar_axial_inertia is zero.
struct SimbodyDeltaOptions {
  double half_width = 0.05;  // half the distance between a pair's two bars (m); not CIIRC's
};

struct SimbodySpinRun {
  SimbodyRun run;
  double max_bar_spin = 0;  // max over samples and bars of |w_bar . bar axis| (rad/s)
};

class SimbodyDelta final : public SimbodyMachineModel {
 public:
  // Builds, realises and assembles the system at home. Throws ParameterError for bad options
  // and Error when the assembly misses the tolerance or Simbody refuses the model.
  explicit SimbodyDelta(std::shared_ptr<const DeltaMachine> machine,
                        const SimbodyModelOptions& options = {},
                        const SimbodyDeltaOptions& delta_options = {});
  std::string description() const override;
  // integrate(), also measuring the bars' spin about their own axes at every sample.
  SimbodySpinRun integrate_watching_spin(const TaskPose& x0, const TaskVector& xdot0,
                                         const SliderForceSchedule& forces,
                                         const std::vector<double>& times,
                                         const SimbodyIntegratorOptions& options = {}) const;
};

// The registry's factory (a Delta machine, else Error).
std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options);

}  // namespace pkmlab::delta
