// The hexapod as a picture (Machine::drawing): the base hexagon through the B_i and its spokes
// from the centre, each leg's cylinder B_i -> B_i + 2 c_cyl n_i and piston rod
// P_i -> P_i - 2 c_rod n_i (the bodies' lengths are not parameters of the models: twice their
// centres of mass' distances from their joints), and the platform hexagon through the P_i.
#include "core/machines/hexapod/hexapod_machine.hpp"

namespace pkmlab::hexapod {

MechanismDrawing HexapodMachine::drawing(const KinematicState& ks) const {
  const State& s = state(ks);
  MechanismDrawing d;
  d.part_names = {"base", "base spokes", "cylinders", "piston rods", "platform"};
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    const Vec3 P = s.pos + s.r[i];
    d.add(DrawingPart::Base, geom_.B(i), geom_.B(j));
    d.add(DrawingPart::Guides, Vec3::Zero(), geom_.B(i));
    const double cyl = std::min(2.0 * proto_.cylinder_com, s.qf(i));
    const double rod = std::min(2.0 * proto_.rod_com, s.qf(i));
    d.add(DrawingPart::Actuated, geom_.B(i), geom_.B(i) + cyl * s.n[i]);
    d.add(DrawingPart::Distal, P, P - rod * s.n[i]);
    d.add(DrawingPart::Platform, P, s.pos + s.r[j]);
    d.joints.push_back(geom_.B(i));
    d.joints.push_back(P);
  }
  return d;
}

}  // namespace pkmlab::hexapod
