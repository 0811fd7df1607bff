// The model validation on the 6-DOF machine, against its limit case: a hexapod whose leg bodies
// are point masses at their joints (each body's centre of mass at its joint, no inertia) is the
// simplified model at w = m_rod / m_l exactly (docs/MODEL.md section 10), so the deviation
// vanishes there, and NLopt finds that w for a common w and for each of the six legs.
#include <gtest/gtest.h>

#include <cmath>

#include "core/machines/registry.hpp"
#include "experiments/studies/validation.hpp"

namespace pkmlab {
namespace {

WSearch search(int global_evals, int local_evals, WCriterion c) {
  WSearch s;
  s.lower = 0.0;
  s.upper = 1.0;
  s.seed = 1;
  s.stages = {
      make_stage("GN_DIRECT_L", global_evals),
      make_stage(c == WCriterion::MaxAbs ? "LN_COBYLA" : "LN_BOBYQA", local_evals, 1e-10, 0.01)};
  return s;
}

MachinePtr lumped_legs() {
  MachinePtr m = default_machine("hexapod");
  for (const char* p : {"prototype.cylinder_axial_inertia", "prototype.rod_axial_inertia",
                        "prototype.cylinder_inertia", "prototype.rod_inertia",
                        "prototype.cylinder_com", "prototype.rod_com"})
    m = m->with_parameter(p, 0.0);
  return m;
}

TEST(ValidationHexapod, DeviationVanishesForPointMassLegsAndNloptFindsTheirW) {
  const MachinePtr proto = lumped_legs();
  const ParameterSet& p = proto->parameters();
  const double w = p["masses.m_rod"] / (p["masses.m_rod"] + p["masses.m_cylinder"]);
  const auto traj = proto->default_trajectory();
  const ValidationMotion motion(proto, *traj, 100.0, DeviationScale::LegPeak);
  ASSERT_EQ(motion.prototype_force(0).size(), 6);
  const auto model_at = [&](double x) { return proto->with_parameter("model.mass_factor_w", x); };
  EXPECT_LT(deviation_stats(motion.deviation(*model_at(w))).max_abs, 1e-9);
  EXPECT_GT(deviation_stats(motion.deviation(*model_at(w + 0.01))).max_abs, 1e-2);

  const OptResult r = optimise_common_w(motion, *model_at(0.5), WCriterion::MaxAbs,
                                        search(30, 80, WCriterion::MaxAbs));
  EXPECT_NEAR(r.x[0], w, 1e-7);
  // One w per leg: the platform joints form two triples 120 deg apart (legs 1, 3, 5 and 2, 4, 6),
  // so moving a mass t from one triple's joints to the other's changes neither the platform's
  // mass, nor its first moment, nor its inertia: w + t (1, -1, 1, -1, 1, -1) gives the same
  // forces, the one direction the forces leave undetermined. NLopt's per-leg optimum is exact and
  // on that line.
  const PerLegIdentifiability id = per_leg_identifiability(motion, *model_at(0.5));
  ASSERT_EQ(id.null_directions, 1);
  ASSERT_EQ(id.null_direction.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(id.null_direction[i], (i % 2 == 0 ? 1.0 : -1.0) / std::sqrt(6.0), 1e-9) << i;
  EXPECT_GT(id.relative_singular_values[4], 1e-3);  // every other direction is determined
  const OptResult legs = optimise_per_leg_w(motion, *model_at(0.5), WCriterion::Rms,
                                            search(300, 1500, WCriterion::Rms));
  ASSERT_EQ(legs.x.size(), 6u);
  EXPECT_LT(legs.objective, 1e-6);
  const double t = legs.x[0] - w;
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(legs.x[i], w + (i % 2 == 0 ? t : -t), 1e-5) << i;
}

// The 3-PRC's three legs are each determined (no null direction).
TEST(ValidationHexapod, ThreeLegsOfThe3PrcAreEachDetermined) {
  const MachinePtr m = default_machine("prc3");
  const auto traj = m->default_trajectory();
  const ValidationMotion motion(m, *traj, 100.0);
  const PerLegIdentifiability id = per_leg_identifiability(motion, *m);
  EXPECT_EQ(id.null_directions, 0);
  EXPECT_TRUE(id.null_direction.empty());
  EXPECT_GT(id.relative_singular_values.back(), 1e-3);
}

// The legs as built: their mass lies along the leg, which no split between the two joints gives,
// so even the best w leaves a deviation (of several percent of a leg's peak force).
TEST(ValidationHexapod, LegsAsBuiltLeaveADeviationAtEveryW) {
  const MachinePtr proto = default_machine("hexapod");
  const auto traj = proto->default_trajectory();
  const ValidationMotion motion(proto, *traj, 100.0, DeviationScale::LegPeak);
  const OptResult r =
      optimise_common_w(motion, *proto, WCriterion::MaxAbs, search(30, 80, WCriterion::MaxAbs));
  EXPECT_GT(r.objective, 5.0);
  EXPECT_GT(r.x[0], 0.0);
  EXPECT_LT(r.x[0], 1.0);
}

}  // namespace
}  // namespace pkmlab
