// Machine::drawing against each machine's geometry, computed here from its parameters: the
// distal links have their lengths, the actuated links sit where the joint values put them, the
// platform is the triangle of its joints around p.
#include <gtest/gtest.h>

#include <cmath>

#include "core/machine.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

using testing::for_states;
using testing::MachineState;
using testing::MachineStates;

std::vector<DrawingSegment> part(const MechanismDrawing& d, DrawingPart p) {
  std::vector<DrawingSegment> out;
  for (const DrawingSegment& s : d.segments)
    if (s.part == p) out.push_back(s);
  return out;
}

double length(const DrawingSegment& s) { return (s.b - s.a).norm(); }

class DrawingAnyMachine : public ::testing::TestWithParam<std::string> {};

TEST_P(DrawingAnyMachine, EveryPartNamedAndDrawnWithJointsOnTheSegments) {
  const MachinePtr m = default_machine(GetParam());
  for_states(MachineStates(*m, 11), 20, [&](const MachineState& st) {
    const MechanismDrawing d = m->drawing(*st.s);
    for (int p = 0; p < kDrawingParts; ++p) {
      EXPECT_FALSE(d.part_names[static_cast<std::size_t>(p)].empty());
      EXPECT_FALSE(part(d, static_cast<DrawingPart>(p)).empty()) << "part " << p;
    }
    ASSERT_FALSE(d.joints.empty());
    for (const Vec3& j : d.joints) {
      double nearest = 1e300;
      for (const DrawingSegment& s : d.segments)
        nearest = std::min({nearest, (s.a - j).norm(), (s.b - j).norm()});
      EXPECT_LT(nearest, 1e-12) << "a joint off every segment's ends";
    }
  });
}

INSTANTIATE_TEST_SUITE_P(Registry, DrawingAnyMachine, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

// The 3-PRC (docs/MODEL.md section 1): rails from the base points A_i = a r_i along
// d_i0 = cos(alpha) r_i - sin(alpha) y, legs of length l, the platform joints p + b r_i.
TEST(DrawingPrc3, LegsSlidersAndPlatformFromTheGeometry) {
  const MachinePtr m = default_machine("prc3");
  const ParameterSet& par = m->parameters();
  const double a = par["machine.a"], b = par["machine.b"], l = par["machine.l"];
  const double alpha = par["machine.alpha_deg"] * std::acos(-1.0) / 180.0;
  for_states(MachineStates(*m, 5), 20, [&](const MachineState& st) {
    const MechanismDrawing d = m->drawing(*st.s);
    const auto legs = part(d, DrawingPart::Distal), sliders = part(d, DrawingPart::Actuated);
    ASSERT_EQ(legs.size(), 3u);
    ASSERT_EQ(sliders.size(), 3u);
    Vec3 centroid = Vec3::Zero();
    for (int i = 0; i < 3; ++i) {
      const double phi = 2.0 * std::acos(-1.0) * i / 3.0;
      const Vec3 r(std::sin(phi), 0.0, std::cos(phi));
      const Vec3 d0 = std::cos(alpha) * r - std::sin(alpha) * Vec3(0, 1, 0);
      const Vec3 C = a * r + st.s->q(i) * d0;  // the slider's R joint at joint value q_i
      EXPECT_NEAR(length(legs[static_cast<std::size_t>(i)]), l, 1e-12);
      EXPECT_LT((legs[static_cast<std::size_t>(i)].a - C).norm(), 1e-12);
      EXPECT_LT(
          (0.5 * (sliders[static_cast<std::size_t>(i)].a + sliders[static_cast<std::size_t>(i)].b) -
           C)
              .norm(),
          1e-12);
      EXPECT_LT((sliders[static_cast<std::size_t>(i)].b - sliders[static_cast<std::size_t>(i)].a)
                    .normalized()
                    .cross(d0)
                    .norm(),
                1e-12);  // along the rail
      centroid += st.p + b * r;
    }
    EXPECT_LT((centroid / 3.0 - st.p).norm(), 1e-12);
  });
}

// The Delta (docs/MODEL.md section 6.1): upper arms of length l1 from A_i = r0 e_i at the angle
// q_i below the horizontal, forearm bars of length l2, platform joints C_i = p + r3 e_i.
TEST(DrawingDelta, ArmsForearmsAndPlatformFromTheGeometry) {
  const MachinePtr m = default_machine("delta");
  const ParameterSet& par = m->parameters();
  const double r0 = par["machine.r0"], r3 = par["machine.r3"];
  const double l1 = par["machine.l1"], l2 = par["machine.l2"];
  for_states(MachineStates(*m, 7), 20, [&](const MachineState& st) {
    const MechanismDrawing d = m->drawing(*st.s);
    const auto arms = part(d, DrawingPart::Actuated), bars = part(d, DrawingPart::Distal);
    ASSERT_EQ(arms.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      const double phi = 2.0 * std::acos(-1.0) * i / 3.0;
      const Vec3 e(std::cos(phi), std::sin(phi), 0.0);
      const DrawingSegment& arm = arms[static_cast<std::size_t>(i)];
      EXPECT_LT((arm.a - r0 * e).norm(), 1e-12);
      EXPECT_NEAR(length(arm), l1, 1e-12);
      EXPECT_NEAR(arm.b.z(), -l1 * std::sin(st.s->q(i)), 1e-12);
      EXPECT_NEAR((arm.b - arm.a).dot(e), l1 * std::cos(st.s->q(i)), 1e-12);
    }
    int forearm_bars = 0;
    for (const DrawingSegment& s : bars)
      if (std::abs(length(s) - l2) < 1e-12) ++forearm_bars;
    EXPECT_EQ(forearm_bars, 6);  // two bars per parallelogram
    double side = 0;
    for (const DrawingSegment& s : part(d, DrawingPart::Platform)) side = std::max(side, length(s));
    EXPECT_NEAR(side, r3 * std::sqrt(3.0), 1e-12);
  });
}

}  // namespace
}  // namespace pkmlab
