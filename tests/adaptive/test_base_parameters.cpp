// The rigid-body prototype's base parameters (Machine::prototype_base_theta, prototype_regressor;
// docs/MODEL.md section 8.2) and their identification, both machines:
// - Y_b theta_b equals the Kane model's M x_ddot + h at random states, velocities, accelerations
//   and random distal-link centres of mass c and inertias, to round-off;
// - the lumped model at c = w, Delta I = 0 is the base model (regressor and parameters);
// - noise-free data return theta_b to 1e-9 with exact derivatives, and to the filter's accuracy
//   with filtered ones, for a rod leg and for c = w with Delta I = 0;
// - the physical-consistency checks pass on the truth and fail on a deliberately bad estimate;
// - with noise, the covariance that accounts for the filter's correlation predicts the spread over
//   seeds (within 30 %), the white-noise one does not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/analysis/identification.hpp"
#include "core/counter_rng.hpp"
#include "core/machines/registry.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

class BaseParametersOnMachine : public ::testing::TestWithParam<std::string> {
 protected:
  MachinePtr machine() const { return default_machine(GetParam()); }
  // The machine with its distal link's centre-of-mass fraction c and centroidal inertia
  // (the 3-PRC's leg inertia I_l, the Delta's per-bar inertia) set.
  MachinePtr with_link(double c, double inertia) const {
    const MachinePtr m = machine();
    ParameterSet p = m->parameters();
    p.set(m->mass_distribution().parameter, c);
    if (GetParam() == "delta") {
      p.set("prototype.bar_inertia", inertia);
      p.set("prototype.bar_axial_inertia", 0.0);
    } else {
      p.set("prototype.leg_inertia", inertia);
    }
    return m->with_parameters(p);
  }
  // The link's m L^2 (per bar for the Delta's inertia parameter).
  double link_inertia_scale() const {
    const BaseParameterBounds b = machine()->prototype_base_bounds();
    const double mL2 = b.link_mass * b.link_length * b.link_length;
    return GetParam() == "delta" ? 0.5 * mL2 : mL2;
  }
};

TEST_P(BaseParametersOnMachine, BaseRegressorIsTheKaneModel) {
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const MachinePtr m = with_link(u(rng), (0.02 + 0.3 * u(rng)) * link_inertia_scale());
    testing::MachineStates states(*m, 100 + static_cast<unsigned>(trial));
    const ParamVector th = m->prototype_base_theta();
    ASSERT_EQ(th.size(), 4);
    ASSERT_EQ(m->prototype_base_names().size(), 4u);
    for (int k = 0; k < 10; ++k) {
      const testing::MachineState st = states.next();
      const Vec3 a = states.vector(5.0);
      RigidBodyDynamics rb;
      m->prototype_dynamics(*st.s, st.xdot, rb);
      const Vec3 f = rb.M * a + rb.h;
      Regressor Y;
      m->prototype_regressor(*st.s, st.xdot, a, Y);
      EXPECT_LE((Y * th - f).norm(), 1e-12 * (f.norm() + 1.0)) << trial << " " << k;
    }
  }
}

TEST_P(BaseParametersOnMachine, LumpedModelIsTheBaseModelAtCEqualToW) {
  const MachinePtr m = machine();
  const MachinePtr lumped = m->with_lumped_prototype();  // c = w, Delta I = 0
  const ParamVector tb = m->lumped_in_base(m->theta());
  const ParamVector tl = lumped->prototype_base_theta();
  for (Eigen::Index j = 0; j < 4; ++j) {
    EXPECT_NEAR(tl(j), tb(j), 1e-12 * (std::abs(tb(j)) + 1.0)) << j;
  }
  EXPECT_NEAR(tl(3), 0.0, 1e-14);
  if (GetParam() == "delta") {  // the lumped theta is theta_b's first three at c = w
    for (Eigen::Index j = 0; j < 3; ++j) EXPECT_NEAR(m->theta()(j), tl(j), 1e-12 * tl(j));
  }
  testing::MachineStates states(*m, 7);
  for (int k = 0; k < 10; ++k) {
    const testing::MachineState st = states.next();
    const Vec3 a = states.vector(5.0);
    Regressor Y, Yb;
    m->regressor(*st.s, st.xdot, a, st.xdot, Y);
    m->prototype_regressor(*st.s, st.xdot, a, Yb);
    const Vec3 f = Y * m->theta();
    EXPECT_LE((Yb * tb - f).norm(), 1e-12 * (f.norm() + 1.0)) << k;
  }
}

// theta_hat from data of `m` along its default trajectory, OLS on the base regressor.
Eigen::VectorXd base_fit(const Machine& m, const MeasurementOptions& o) {
  const auto traj = m.default_trajectory();
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(m, measure_motion(m, *traj, o), Phi, y, RegressorKind::Prototype);
  return weighted_least_squares(Phi, y).theta;
}

// max_j |theta_hat_j - theta_j| / scale_j, scale_j = |theta_j| for the masses, inertias and
// moments, and the link's m L^2 for Delta I (which may be 0).
double max_error(const Machine& m, const Eigen::VectorXd& est) {
  const ParamVector th = m.prototype_base_theta();
  const BaseParameterBounds b = m.prototype_base_bounds();
  double e = 0;
  for (Eigen::Index j = 0; j < th.size(); ++j) {
    const double sc =
        j == b.inertia_excess ? b.link_mass * b.link_length * b.link_length : std::abs(th(j));
    e = std::max(e, std::abs(est(j) - th(j)) / sc);
  }
  return e;
}

// The filter (window 51, order 4 at 1 kHz, identify.toml's) differentiates the sampled joint
// positions with an error of the order of the motion's fifth derivative times the window's
// fifth moment: along Eq. 21 and D1 the recovered parameters stay within 2e-4 of their scale.
TEST_P(BaseParametersOnMachine, NoiseFreeDataReturnTheBaseParameters) {
  for (const MachinePtr& m : {machine(), machine()->with_lumped_prototype()}) {
    MeasurementOptions o;
    o.exact_derivatives = true;
    const double exact = max_error(*m, base_fit(*m, o));
    EXPECT_LE(exact, 1e-9);
    o.exact_derivatives = false;
    o.sg_half = 25;
    o.sg_order = 4;
    const double filtered = max_error(*m, base_fit(*m, o));
    RecordProperty("exact_max_error", std::to_string(exact));
    RecordProperty("filtered_max_error", std::to_string(filtered));
    EXPECT_LE(filtered, 2e-4);
  }
}

TEST_P(BaseParametersOnMachine, ConsistencyChecksPassOnTheTruthAndFailOnABadEstimate) {
  const MachinePtr m = machine();
  const BaseParameterBounds b = m->prototype_base_bounds();
  const std::vector<std::string> names = m->prototype_base_names();
  const Eigen::VectorXd th = m->prototype_base_theta();
  const Eigen::MatrixXd cov = 1e-8 * Eigen::MatrixXd::Identity(4, 4);
  for (const ConsistencyCheck& c : base_consistency(b, names, th, cov)) {
    EXPECT_TRUE(c.pass) << c.name;
    EXPECT_GT(c.margin_sd, 0.0) << c.name;
  }
  // c = 0.5 from the truth (both machines' defaults).
  const double c = b.fraction_gradient.head(4).dot(th) + b.fraction_offset;
  EXPECT_NEAR(c, 0.5, 1e-12);
  // A bad estimate: the link's centre of mass beyond its platform end, a positive Delta I.
  Eigen::VectorXd bad = th;
  bad += (1.0 - c + 0.2) / b.fraction_gradient.squaredNorm() *
         Eigen::VectorXd(b.fraction_gradient.head(4));
  bad(b.inertia_excess) = 0.01;
  int failed = 0;
  for (const ConsistencyCheck& k : base_consistency(b, names, bad, cov)) {
    if (!k.pass) {
      ++failed;
      EXPECT_LT(k.margin_sd, 0.0) << k.name;
    }
  }
  EXPECT_GE(failed, 2);
}

INSTANTIATE_TEST_SUITE_P(Machines, BaseParametersOnMachine,
                         ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

// The 3-PRC along Eq. 21 with force noise through the filter (window 51): the spread of the OLS
// estimate over 40 seeds against the mean predicted standard deviations, with the filter's
// correlation (Parzen window 8 sg_half, as the study) and without. The smoothed noise's
// per-sample variance is sum c_j^2 = 0.069 of the white noise's while the estimate sees the
// white noise's long-run variance: the white-noise formula is low by about sqrt(0.069) = 0.26.
TEST(BaseParameterCovariance, FilterCorrelationPredictsTheSpread) {
  const MachinePtr m = default_machine("prc3");
  const auto traj = m->default_trajectory();
  MeasurementOptions o;
  o.f_noise = 0.05;
  o.sg_half = 25;
  o.sg_order = 4;
  const int trials = 40;
  Eigen::MatrixXd est(trials, 4);
  Eigen::Vector4d sd_hac = Eigen::Vector4d::Zero(), sd_naive = Eigen::Vector4d::Zero();
  for (int t = 0; t < trials; ++t) {
    o.seed = rng::derive_key(14, 1403, static_cast<std::uint64_t>(t));
    Eigen::MatrixXd Phi;
    Eigen::VectorXd y;
    stacked_regressor(*m, measure_motion(*m, *traj, o), Phi, y, RegressorKind::Prototype);
    const LeastSquaresResult r = weighted_least_squares(Phi, y);
    est.row(t) = r.theta.transpose();
    const Eigen::MatrixXd cov = correlated_covariance(Phi, y - Phi * r.theta, {}, 8 * o.sg_half);
    sd_hac += cov.diagonal().cwiseSqrt() / trials;
    sd_naive += r.std_dev / trials;
  }
  const Eigen::RowVectorXd mean = est.colwise().mean();
  for (int j = 0; j < 4; ++j) {
    const double sd = std::sqrt((est.col(j).array() - mean(j)).square().sum() / (trials - 1));
    RecordProperty("sd_ratio_hac_" + std::to_string(j), std::to_string(sd_hac(j) / sd));
    RecordProperty("sd_ratio_naive_" + std::to_string(j), std::to_string(sd_naive(j) / sd));
    EXPECT_NEAR(sd_hac(j) / sd, 1.0, 0.3) << j;
    EXPECT_TRUE(sd_naive(j) / sd < 0.5 || sd_naive(j) / sd > 2.0) << j << " " << sd_naive(j) / sd;
  }
}

}  // namespace
}  // namespace pkmlab
