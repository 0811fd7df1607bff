// The 3-PRC as a picture (Machine::drawing): the base triangle through the rails' upper ends, the
// three inclined rails over the sliders' strokes, each slider as a short block on its rail, the
// legs from the sliders' R joints to the C joints, and the platform triangle through its
// attachment points p + b r_i with the C joints' offsets B_i - (p + b r_i) along s_i0.
#include "core/machines/prc3/prc3_machine.hpp"

namespace pkmlab::prc3 {

MechanismDrawing Prc3Machine::drawing(const KinematicState& ks) const {
  const State& s = state(ks);
  MechanismDrawing d;
  d.part_names = {"base", "rails", "sliders", "legs", "platform"};
  // The slider drawn as a block a tenth of the stroke long, centred on its R joint.
  const double block = 0.05 * geom_.params().d_max;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Vec3 top_i = geom_.A(i) + joints_[i].lower * geom_.d0(i);
    const Vec3 top_j = geom_.A(j) + joints_[j].lower * geom_.d0(j);
    d.add(DrawingPart::Base, top_i, top_j);
    d.add(DrawingPart::Guides, top_i, geom_.A(i) + joints_[i].upper * geom_.d0(i));
    d.add(DrawingPart::Actuated, s.C[i] - block * geom_.d0(i), s.C[i] + block * geom_.d0(i));
    d.add(DrawingPart::Distal, s.C[i], s.B[i]);
    const Vec3 attach_i = s.pf + geom_.b() * geom_.r(i);
    const Vec3 attach_j = s.pf + geom_.b() * geom_.r(j);
    d.add(DrawingPart::Platform, attach_i, attach_j);
    d.add(DrawingPart::Platform, attach_i, s.B[i]);
    d.joints.push_back(s.C[i]);
    d.joints.push_back(s.B[i]);
  }
  return d;
}

}  // namespace pkmlab::prc3
