// The 3-PRC machine on Simbody 3.7 (solvers/simbody/simbody_model.hpp). The multibody model
// (ground = the base frame O, y up, gravity -g y_hat):
//   platform  a Translation mobilizer on ground: q = p, u = x_dot (it cannot rotate);
//   limb i    a Slider on ground along the rail d_i0 through A_i (q = d_i), then the leg on a Pin
//             about s_i0 at the slider (q = theta_i, zero at home);
//   C joint   Constraint::PointOnLine: the leg's lower end B_i stays on the line through B'_i
//             along s_i0, fixed in the platform (2 equations per limb; the platform cannot rotate,
//             so no orientation constraint is needed and the loop is not over-constrained).
// 9 mobilities - 6 constraint equations = 3 degrees of freedom. Masses, the legs' centre of mass
// (fraction c from C_i) and their inertia about s_i0 come from the machine's prototype; each leg
// is a physical rod (axial inertia m_l r^2 / 2 for a small radius r, so the triangle inequality
// Simbody checks holds). Assembled at home at construction: the sliders are locked at d = 0,
// Simbody's Assembler finds the platform and the legs, and the result is checked.
#pragma once

#include <memory>

#include "core/machines/prc3/prc3_machine.hpp"
#include "solvers/simbody/simbody_model.hpp"

namespace pkmlab::prc3 {

class SimbodyPrc3 final : public SimbodyMachineModel {
 public:
  // Builds, realises and assembles the system at home. Throws ParameterError for bad options
  // and Error when the assembly misses the tolerance or Simbody refuses the model.
  explicit SimbodyPrc3(std::shared_ptr<const Prc3Machine> machine,
                       const SimbodyModelOptions& options = {});
  std::string description() const override;
};

// The registry's factory (a 3-PRC machine, else Error).
std::unique_ptr<SimbodyModel> make_simbody_model(const MachinePtr& machine,
                                                 const SimbodyModelOptions& options);

}  // namespace pkmlab::prc3
