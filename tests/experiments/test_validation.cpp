// The model validation and the NLopt search for w, against independent computations: legs of two
// point masses (where the simplified model is exact), the rigid-body model with another leg
// inertia, statics, a fine grid of the same objective, and the RMS optimum's closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/errors.hpp"
#include "core/machines/prc3/helix.hpp"
#include "core/machines/prc3/prc3_machine.hpp"
#include "experiments/studies/validation.hpp"
#include "tests/support/fixtures.hpp"

namespace pkmlab::prc3 {
namespace {

constexpr double kL = 0.4, kG = 9.807;

WSearch search(int global_evals, int local_evals, WCriterion c, double lower = 0.0,
               double upper = 1.0) {
  WSearch s;
  s.lower = lower;
  s.upper = upper;
  s.seed = 1;
  s.stages = {
      make_stage("GN_DIRECT_L", global_evals),
      make_stage(c == WCriterion::MaxAbs ? "LN_COBYLA" : "LN_BOBYQA", local_evals, 1e-10, 0.01)};
  return s;
}

// The controllers' side: the paper's machine with its simplified model at w.
MachinePtr model_at(double w, MlReading reading = MlReading::Consistent) {
  return testing::paper_model(1.0, w, reading);
}

// The prototype's side: the paper's machine (Table 1) with the rigid-body prototype rb.
MachinePtr prototype(const RigidBodyModel& rb) {
  return Prc3Machine::make(MachineParams{}, rb, SimplifiedModel{});
}

struct PaperSetup {
  Geometry geom = testing::paper_geometry();
  HelixTrajectory traj{geom.h0()};
};

// The per-leg model with w_i = w is Eqs. 6-7 and 20 (core's simplified model), both readings.
TEST(Validation, PerLegModelWithEqualFactorsIsTheSimplifiedModel) {
  const PaperSetup su;
  testing::RandomStates rs(41);
  double worst = 0;
  for (const MlReading reading : {MlReading::Consistent, MlReading::Printed})
    for (double w : {0.0, 0.3, 0.58, 1.0})
      for (int k = 0; k < 30; ++k) {
        State s;
        compute_kinematics(su.geom, rs.position(su.geom), s);
        const Vec3 v = rs.vector(0.3), a = rs.vector(3.0);
        const MachinePtr m = model_at(w, reading);
        const Vec3 f0 = m->simplified_inverse_dynamics(s, v, a);
        const Vec3 f1 = m->per_leg_inverse_dynamics(s, v, a, Vec3::Constant(w));
        worst = std::max(worst, (f1 - f0).norm() / f0.norm());
      }
  EXPECT_LT(worst, 1e-13);
  State s;
  compute_kinematics(su.geom, su.geom.home(), s);
  EXPECT_THROW(
      model_at(0.5)->per_leg_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero(), Vec3(0.5, 1.2, 0.5)),
      ParameterError);
}

// A prototype whose legs are two point masses at w is the simplified model at that w (MODEL.md
// section 3): the deviation vanishes there, and NLopt's w* finds it, for a common w and per leg.
TEST(Validation, DeviationVanishesForPointMassLegsAndNloptFindsTheirW) {
  const PaperSetup su;
  for (double w : {0.3, 0.58, 0.75}) {
    const MachinePtr proto = prototype(RigidBodyModel::point_mass_legs(Masses{}, w, kL, kG));
    const ValidationMotion motion(proto, su.traj, 250.0);
    const DeviationStats at_w = deviation_stats(motion.deviation(*model_at(w)));
    EXPECT_LT(at_w.max_abs, 1e-10) << "w = " << w;
    EXPECT_GT(deviation_stats(motion.deviation(*model_at(w + 0.01))).max_abs, 1e-3);

    const OptResult r = optimise_common_w(motion, *model_at(0.5), WCriterion::MaxAbs,
                                          search(30, 80, WCriterion::MaxAbs));
    EXPECT_NEAR(r.x[0], w, 1e-8) << "w = " << w;
    EXPECT_LT(r.objective, 1e-6);
    const OptResult p = optimise_per_leg_w(motion, *model_at(0.5), WCriterion::Rms,
                                           search(150, 300, WCriterion::Rms));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.x[i], w, 1e-5) << "w = " << w << ", leg " << i;
  }
}

// At w = 1/2 with uniform rods (centre of mass at mid-length) the deviation is small, and it has
// the structure the model predicts: the gravity part is exact (statics splits each leg 50/50), so
// at rest the deviation is zero along the whole path; for w above (below) 1/2 the static
// deviation is positive (negative) everywhere; and the dynamic deviation is exactly that of the
// legs' rotational inertia, w (1 - w) m_l l^2 = m_l l^2 / 4 in the model against m_l l^2 / 12.
TEST(Validation, DeviationAtOneHalfIsTheLegInertiaAndStaticsIsExact) {
  const PaperSetup su;
  const RigidBodyModel rods = RigidBodyModel::uniform_rods(Masses{}, kL, kG);
  const MachinePtr rods_machine = prototype(rods);
  const ValidationMotion motion(rods_machine, su.traj, 500.0);
  const std::vector<JointVector> dev = motion.deviation(*model_at(0.5));
  const DeviationStats st = deviation_stats(dev);
  EXPECT_LT(st.max_abs, 2.0);
  EXPECT_GT(st.max_abs, 0.1);  // the inertia difference is visible

  RigidBodyModel heavy = rods;
  heavy.leg_inertia = 0.25 * Masses{}.m_l * kL * kL;  // two point masses at 1/2
  const ValidationMotion motion_heavy(prototype(heavy), su.traj, 500.0);
  double worst = 0;
  for (std::size_t k = 0; k < motion.size(); ++k) {
    const JointVector expected =
        100.0 * (motion_heavy.prototype_force(k) - motion.prototype_force(k))
                    .cwiseQuotient(motion.prototype_force(k));
    worst = std::max(worst, (dev[k] - expected).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-10);

  State s;
  double static_worst = 0;
  for (int k = 0; k <= 40; ++k) {
    compute_kinematics(su.geom, su.traj.sample(0.05 * k).p, s);
    const Vec3 fp = rods_machine->prototype_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
    const Vec3 f5 = model_at(0.5)->simplified_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
    static_worst = std::max(static_worst, (f5 - fp).cwiseQuotient(fp).cwiseAbs().maxCoeff());
    for (double w : {0.3, 0.7}) {
      const Vec3 fw = model_at(w)->simplified_inverse_dynamics(s, Vec3::Zero(), Vec3::Zero());
      const Vec3 d = (fw - fp).cwiseQuotient(fp);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(d(i) > 0, w > 0.5) << "t = " << 0.05 * k;
    }
  }
  EXPECT_LT(static_worst, 1e-14);
}

// NLopt's w* against a fine grid of the same objective, for both criteria: within the grid
// spacing, and at least as good as the grid's best.
TEST(Validation, NloptWStarAgreesWithAFineGrid) {
  const PaperSetup su;
  const ValidationMotion motion(prototype(RigidBodyModel::uniform_rods(Masses{}, kL, kG)), su.traj,
                                250.0);
  const double h = 1e-3;
  for (const WCriterion c : {WCriterion::MaxAbs, WCriterion::Rms}) {
    double grid_w = 0, grid_f = INFINITY;
    for (int j = 0; j <= 1000; ++j) {
      const double w = j * h;
      const double f = criterion_value(deviation_stats(motion.deviation(*model_at(w))), c);
      if (f < grid_f) grid_f = f, grid_w = w;
    }
    const OptResult r = optimise_common_w(motion, *model_at(0.58), c, search(60, 100, c));
    EXPECT_NEAR(r.x[0], grid_w, h) << criterion_name(c);
    EXPECT_LE(r.objective, grid_f + 1e-12) << criterion_name(c);
    EXPECT_EQ(r.stages.back().stopping_reason, "xtol_reached") << criterion_name(c);
    EXPECT_GT(grid_w, 0.45);
    EXPECT_LT(grid_w, 0.6);
  }
}

// The model's forces are affine in w (Eqs. 6-7, M_l = w m_l I), so the deviation is
// d_k(w) = a_k + w b_k and the RMS optimum is w* = -sum a_k b_k / sum b_k^2, a closed form.
TEST(Validation, RmsOptimumMatchesItsClosedForm) {
  const PaperSetup su;
  const ValidationMotion motion(prototype(RigidBodyModel::uniform_rods(Masses{}, kL, kG)), su.traj,
                                250.0);
  const std::vector<JointVector> d0 = motion.deviation(*model_at(0.0));
  const std::vector<JointVector> d1 = motion.deviation(*model_at(1.0));
  const std::vector<JointVector> d3 = motion.deviation(*model_at(0.3));
  double ab = 0, bb = 0, affine = 0;
  for (std::size_t k = 0; k < d0.size(); ++k) {
    const JointVector b = d1[k] - d0[k];
    ab += d0[k].dot(b);
    bb += b.squaredNorm();
    affine = std::max(affine, (d0[k] + 0.3 * b - d3[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(affine, 1e-11);
  const double w_closed = -ab / bb;
  const OptResult r =
      optimise_common_w(motion, *model_at(0.58), WCriterion::Rms, search(60, 100, WCriterion::Rms));
  EXPECT_NEAR(r.x[0], w_closed, 1e-7);
}

// One w per leg is at least as good as the common w (it contains it), and it is a minimum: no
// point of a small grid around it is better (the criteria are convex in w: local is global).
TEST(Validation, PerLegOptimumIsAtLeastAsGoodAsTheCommonOne) {
  const PaperSetup su;
  const ValidationMotion motion(prototype(RigidBodyModel::uniform_rods(Masses{}, kL, kG)), su.traj,
                                250.0);
  const MachinePtr mp = model_at(0.58);
  const Machine& m = *mp;
  for (const WCriterion c : {WCriterion::MaxAbs, WCriterion::Rms}) {
    const OptResult common = optimise_common_w(motion, m, c, search(60, 100, c));
    const OptResult per_leg = optimise_per_leg_w(motion, m, c, search(300, 600, c));
    EXPECT_LE(per_leg.objective, common.objective + 1e-12) << criterion_name(c);
    EXPECT_LT(per_leg.objective, common.objective) << criterion_name(c);
    const double h = 1e-3;
    double best_neighbour = INFINITY;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          if (i == 0 && j == 0 && k == 0) continue;
          const Vec3 w = Vec3(per_leg.x[0] + i * h, per_leg.x[1] + j * h, per_leg.x[2] + k * h);
          best_neighbour = std::min(
              best_neighbour, criterion_value(deviation_stats(motion.deviation_per_leg(m, w)), c));
        }
    EXPECT_GE(best_neighbour, per_leg.objective - 1e-9) << criterion_name(c);
  }
}

// The leg centre-of-mass fraction that gives a target w*: the prototype with that fraction has
// its w* at the target; and statics alone would put it at c = w (so it lies near the target).
TEST(Validation, ComFractionGivesTheTargetW) {
  const PaperSetup su;
  const MachinePtr rods = prototype(RigidBodyModel::uniform_rods(Masses{}, kL, kG));
  const WSearch s = search(30, 60, WCriterion::MaxAbs);
  const ComFractionResult r =
      com_fraction_for_w(rods, "prototype.leg_com_fraction", su.traj, 100.0, *model_at(0.58),
                         WCriterion::MaxAbs, s, 0.58, 1e-4);
  ASSERT_TRUE(r.c.has_value());
  EXPECT_NEAR(r.w_star_at_c, 0.58, 1e-3);
  const MachinePtr proto = rods->with_parameter("prototype.leg_com_fraction", *r.c);
  const ValidationMotion motion(proto, su.traj, 100.0);
  EXPECT_NEAR(optimise_common_w(motion, *model_at(0.5), WCriterion::MaxAbs, s).x[0], 0.58, 1e-3);
  EXPECT_NEAR(*r.c, 0.58, 0.05);
  EXPECT_LT(r.w_star_at_0, 0.58);
  EXPECT_GT(r.w_star_at_1, 0.58);
}

TEST(Validation, BadInputIsRefused) {
  const PaperSetup su;
  const MachinePtr rods = prototype(RigidBodyModel::uniform_rods(Masses{}, kL, kG));
  EXPECT_THROW(ValidationMotion(rods, su.traj, 0.0), ParameterError);
  const ValidationMotion motion(rods, su.traj, 50.0);
  EXPECT_THROW(optimise_common_w(motion, *model_at(0.5), WCriterion::Rms,
                                 search(10, 10, WCriterion::Rms, 0.7, 0.2)),
               ParameterError);
  EXPECT_THROW(deviation_stats({}), Error);
}

}  // namespace
}  // namespace pkmlab::prc3
