// Identification on the regressor (core/analysis/identification.hpp), every machine:
// - noise-free data of the simplified model with exact derivatives return its theta to
//   round-off; with the Savitzky-Golay derivatives from sampled positions, within 1e-3;
// - the filter differentiates polynomials of its order exactly;
// - base parameters: a duplicated (dependent) column is found and combined;
// - from the prototype: the closed-form best w agrees with the model validation's NLopt w* (RMS
//   criterion, experiments/studies/validation.hpp; clamped to its box [0, 1]), and the free least
//   squares fits at least as well as the lumped model at that w.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/analysis/identification.hpp"
#include "core/machines/registry.hpp"
#include "experiments/studies/validation.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

class IdentificationOnMachine : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr truth() const { return default_machine(GetParam()); }
};

double max_rel(const Eigen::VectorXd& a, const ParamVector& b) {
  double m = 0;
  for (Eigen::Index j = 0; j < b.size(); ++j) m = std::max(m, std::abs(a(j) / b(j) - 1.0));
  return m;
}

TEST_P(IdentificationOnMachine, SimplifiedModelDataReturnTheta) {
  const MachinePtr m = truth();
  const auto traj = m->default_trajectory();
  MeasurementOptions o;
  o.forces = ForceSource::Simplified;
  o.exact_derivatives = true;
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(*m, measure_motion(*m, *traj, o), Phi, y);
  const LeastSquaresResult exact = weighted_least_squares(Phi, y);
  EXPECT_EQ(exact.base.rank, m->theta().size());
  EXPECT_LE(max_rel(exact.theta, m->theta()), 1e-10);
  EXPECT_LE(exact.residual_rms, 1e-10 * y.cwiseAbs().maxCoeff());
  EXPECT_GT(exact.condition, 1.0);
  // Filtered derivatives of the sampled joint positions (no noise, no quantisation).
  o.exact_derivatives = false;
  stacked_regressor(*m, measure_motion(*m, *traj, o), Phi, y);
  const LeastSquaresResult filtered = weighted_least_squares(Phi, y);
  RecordProperty("filtered_max_rel_error", std::to_string(max_rel(filtered.theta, m->theta())));
  EXPECT_LE(max_rel(filtered.theta, m->theta()), 1e-3);
}

TEST_P(IdentificationOnMachine, NoisyDataStayWithinTheirStandardDeviations) {
  const MachinePtr m = truth();
  const auto traj = m->default_trajectory();
  MeasurementOptions o;
  o.forces = ForceSource::Simplified;
  o.exact_derivatives = true;  // noise on the forces only: the textbook case
  o.f_noise = 0.2;
  o.seed = 3;
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(*m, measure_motion(*m, *traj, o), Phi, y);
  const LeastSquaresResult r = weighted_least_squares(Phi, y);
  EXPECT_NEAR(std::sqrt(r.sigma2), 0.2, 0.02);  // the noise level, recovered
  for (Eigen::Index j = 0; j < r.theta.size(); ++j) {
    EXPECT_GT(r.std_dev(j), 0.0);
    EXPECT_LE(std::abs(r.theta(j) - m->theta()(j)), 5 * r.std_dev(j)) << j;
  }
}

TEST(SavitzkyGolay, DifferentiatesPolynomialsOfItsOrderExactly) {
  const double dt = 1e-3;
  std::vector<double> y;
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    y.push_back(1.0 - 2.0 * t + 3.0 * t * t - 4.0 * t * t * t + 5.0 * t * t * t * t);
  }
  const FilteredSignal f = savitzky_golay(y, dt, 8, 4);
  ASSERT_EQ(f.y.size(), 200u - 16u);
  for (std::size_t i = 0; i < f.y.size(); ++i) {
    const double t = static_cast<double>(i + 8) * dt;
    EXPECT_NEAR(f.y[i], y[i + 8], 1e-12);
    EXPECT_NEAR(f.dy[i], -2.0 + 6.0 * t - 12.0 * t * t + 20.0 * t * t * t, 1e-8);
    EXPECT_NEAR(f.ddy[i], 6.0 - 24.0 * t + 60.0 * t * t, 1e-4);
  }
}

TEST(BaseParameters, FindsADependentColumnAndItsCombination) {
  // Columns: a, b, 2 a - b (dependent): rank 2, the third column a combination of the others.
  Eigen::MatrixXd Phi(50, 3);
  for (int i = 0; i < 50; ++i) {
    const double t = 0.1 * i;
    Phi(i, 0) = std::sin(t);
    Phi(i, 1) = std::cos(2 * t) + 0.1 * t;
    Phi(i, 2) = 2 * Phi(i, 0) - Phi(i, 1);
  }
  const BaseParameters b = base_parameters(Phi);
  EXPECT_EQ(b.rank, 2);
  ASSERT_EQ(b.dependent.size(), 1u);
  // Phi_dep = Phi_indep beta: check against the columns themselves.
  Eigen::MatrixXd Pi(50, 2);
  for (int k = 0; k < 2; ++k) Pi.col(k) = Phi.col(b.independent[static_cast<std::size_t>(k)]);
  EXPECT_LE((Pi * b.beta - Phi.col(b.dependent[0])).norm(), 1e-12 * Phi.norm());
  // Least squares on it: theta = (1, 1, 1) is seen as its identifiable combination.
  const Eigen::VectorXd y = Phi * Eigen::Vector3d(1, 1, 1);
  const LeastSquaresResult r = weighted_least_squares(Phi, y);
  EXPECT_EQ(r.base.rank, 2);
  EXPECT_LE((Phi * r.theta - y).norm(), 1e-12 * y.norm());
  EXPECT_EQ(r.theta(b.dependent[0]), 0.0);
  EXPECT_TRUE(std::isinf(condition_number(Phi)) || condition_number(Phi) > 1e12);
}

TEST_P(IdentificationOnMachine, PrototypeBestLumpedFitIsTheValidationsW) {
  const MachinePtr m = truth();
  const auto traj = m->default_trajectory();
  MeasurementOptions o;  // the validation's samples: 1 kHz on [0, 2] s, exact motion
  o.exact_derivatives = true;
  const std::vector<IdentificationSample> data = measure_motion(*m, *traj, o);
  // The validation's RMS criterion as weights: 1 / f_proto^2 (the 3-PRC's percent deviation) or
  // 1 / (the leg's peak |f|)^2 (the Delta's torques, which cross zero).
  const DeviationScale scale =
      GetParam() == "delta" ? DeviationScale::LegPeak : DeviationScale::Instantaneous;
  const ValidationMotion motion(m, *traj, 1000.0, scale);
  ASSERT_EQ(motion.size(), data.size());
  const Eigen::Index nq = m->nq();  // one weight per joint force
  Eigen::VectorXd w(nq * static_cast<Eigen::Index>(data.size()));
  for (std::size_t k = 0; k < data.size(); ++k)
    for (Eigen::Index i = 0; i < nq; ++i) {
      const double sc = scale == DeviationScale::LegPeak ? motion.leg_peak_force()(i)
                                                         : motion.prototype_force(k)(i);
      w(nq * static_cast<Eigen::Index>(k) + i) = 1.0 / (sc * sc);
    }
  const double w_fit = best_fit_w(*m, data, w);
  WSearch search;
  search.stages = {make_stage("GN_DIRECT_L", 60), make_stage("LN_BOBYQA", 60, 1e-9, 0.01)};
  const OptResult r = optimise_common_w(motion, *m, WCriterion::Rms, search);
  RecordProperty("w_fit", std::to_string(w_fit));
  RecordProperty("w_star_nlopt", std::to_string(r.x[0]));
  // The RMS criterion's square is a convex quadratic in w (the forces are affine in it), so the
  // validation's optimum on its box [0, 1] is the closed form clamped to the box: the 3-DOF
  // machines' w_fit lies inside it (the closed form itself), the hexapod's below it (its legs'
  // inertia and first moments, which the point masses miss, push w_fit to -0.35 along H1; w* = 0).
  const double w_box = std::clamp(w_fit, search.lower, search.upper);
  RecordProperty("w_fit_inside_box", w_box == w_fit ? "yes" : "no");
  EXPECT_NEAR(w_box, r.x[0], 1e-6);
  if (GetParam() != "hexapod") {
    EXPECT_EQ(w_box, w_fit);
  }
  // The family is affine in w, and the free fit of theta is at least as good as theta(w_fit).
  const WFamily fam = w_family(*m, *m, data);
  EXPECT_LE(fam.affinity_error, 1e-12);
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(*m, data, Phi, y);
  const LeastSquaresResult free = weighted_least_squares(Phi, y, w);
  const Eigen::VectorXd th_w = fam.theta_at_0 + w_fit * (fam.theta_at_1 - fam.theta_at_0);
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const double res_free = (sw.asDiagonal() * (y - Phi * free.theta)).norm();
  const double res_w = (sw.asDiagonal() * (y - Phi * th_w)).norm();
  EXPECT_LE(res_free, res_w * (1 + 1e-12));
  // theta_eff at the machine's own w is its theta.
  const double w0 = m->parameters()["model.mass_factor_w"];
  const Eigen::VectorXd th_w0 = fam.theta_at_0 + w0 * (fam.theta_at_1 - fam.theta_at_0);
  EXPECT_LE(max_rel(th_w0, m->theta()), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Machines, IdentificationOnMachine,
                         ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
