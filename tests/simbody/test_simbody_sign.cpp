// The sign of the forces Simbody reports for prescribed motion, on one body: a block of mass m on
// a vertical slider under gravity, its acceleration prescribed (Motion::Custom at acceleration
// level, as SimbodyPrototype::inverse_dynamics does for the sliders). Newton: the force to apply
// along the slider is f = m (a + g). Simbody's tau is its negative: SimbodyPrototype reads
// f = -tau. The same force applied as a mobility force reproduces the acceleration.
//
// Compiled as C++17 without NDEBUG, like the Simbody-facing library (TOOLCHAIN.md).
#ifdef NDEBUG
#error "Simbody-facing code must be compiled without NDEBUG (see TOOLCHAIN.md, Simbody trap 2)"
#endif

#include <Simbody.h>
#include <gtest/gtest.h>

namespace {

class PrescribedAcceleration final : public SimTK::Motion::Custom::Implementation {
 public:
  explicit PrescribedAcceleration(double a) : a_(a) {}
  Implementation* clone() const override { return new PrescribedAcceleration(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Acceleration;
  }
  void calcPrescribedAcceleration(const SimTK::State&, int, SimTK::Real* udot) const override {
    udot[0] = a_;
  }

 private:
  double a_;
};

constexpr double kMass = 2.5, kG = 9.807, kAccel = 1.5;

struct OneBody {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Slider slider;
  SimTK::Force::MobilityConstantForce push;
  SimTK::Motion::Custom motion;
  explicit OneBody(bool prescribed) {
    SimTK::Force::UniformGravity(forces, matter, SimTK::Vec3(0, -kG, 0));
    const SimTK::Body::Rigid body(SimTK::MassProperties(
        kMass, SimTK::Vec3(0), kMass * SimTK::UnitInertia::brick(0.1, 0.1, 0.1)));
    // Slider along ground's y (the slider's x axis rotated onto y): u > 0 is upward.
    const SimTK::Rotation x_to_y(SimTK::Pi / 2, SimTK::ZAxis);
    slider = SimTK::MobilizedBody::Slider(matter.updGround(), SimTK::Transform(x_to_y), body,
                                          SimTK::Transform(x_to_y));
    push = SimTK::Force::MobilityConstantForce(forces, slider, 0.0);
    if (prescribed) motion = SimTK::Motion::Custom(slider, new PrescribedAcceleration(kAccel));
    system.realizeTopology();
  }
};

TEST(SimbodySign, PrescribedMotionForceIsMinusTheAppliedForce) {
  OneBody ob(true);
  SimTK::State st = ob.system.getDefaultState();
  ob.system.realize(st, SimTK::Stage::Acceleration);
  EXPECT_NEAR(ob.slider.getOneUDot(st, SimTK::MobilizerUIndex(0)), kAccel, 1e-14);
  const double tau = ob.slider.getOneTau(st, SimTK::MobilizerUIndex(0));
  const double f_needed = kMass * (kAccel + kG);
  EXPECT_NEAR(tau, -f_needed, 1e-12);  // opposite sign to the force one must apply
}

TEST(SimbodySign, TheForceFoundProducesTheAcceleration) {
  OneBody ob(false);
  SimTK::State st = ob.system.getDefaultState();
  ob.push.setForce(st, kMass * (kAccel + kG));
  ob.system.realize(st, SimTK::Stage::Acceleration);
  EXPECT_NEAR(ob.slider.getOneUDot(st, SimTK::MobilizerUIndex(0)), kAccel, 1e-13);
}

}  // namespace
