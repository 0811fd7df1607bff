// The Delta as a picture (Machine::drawing): the base triangle through the motor axes' points
// A_i, each motor axis as a short segment along a_i, the upper arms A_i -> B_i, the forearms as
// parallelograms of two bars B_i +- h a_i -> C_i +- h a_i (h = r3 / 4: the bars' spacing is not a
// parameter of the models, which lump each pair on its centre line), and the platform triangle
// through the C_i.
#include "core/machines/delta/delta_machine.hpp"

namespace pkmlab::delta {

MechanismDrawing DeltaMachine::drawing(const KinematicState& ks) const {
  const State& s = state(ks);
  MechanismDrawing d;
  d.part_names = {"base", "motor axes", "upper arms", "forearms", "platform"};
  const double axis = 0.25 * geom_.params().r0, h = 0.25 * geom_.r3();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    d.add(DrawingPart::Base, geom_.A(i), geom_.A(j));
    d.add(DrawingPart::Guides, geom_.A(i) - axis * geom_.a(i), geom_.A(i) + axis * geom_.a(i));
    d.add(DrawingPart::Actuated, geom_.A(i), s.B[i]);
    for (const double side : {-1.0, 1.0}) {
      const Vec3 off = side * h * geom_.a(i);
      d.add(DrawingPart::Distal, s.B[i] + off, s.C[i] + off);
    }
    d.add(DrawingPart::Distal, s.B[i] - h * geom_.a(i), s.B[i] + h * geom_.a(i));
    d.add(DrawingPart::Platform, s.C[i], s.C[j]);
    d.add(DrawingPart::Platform, s.C[i] - h * geom_.a(i), s.C[i] + h * geom_.a(i));
    d.joints.push_back(geom_.A(i));
    d.joints.push_back(s.B[i]);
    d.joints.push_back(s.C[i]);
  }
  return d;
}

}  // namespace pkmlab::delta
