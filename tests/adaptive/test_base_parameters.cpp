// The rigid-body prototype's base parameters (Machine::prototype_base_theta, prototype_regressor;
// docs/MODEL.md section 8.2) and their identification, every machine:
// - Y_b theta_b equals the Kane model's M x_ddot + h at random states, velocities, accelerations
//   and random distal-link centres of mass c and inertias (the hexapod: both leg bodies'), to
//   round-off;
// - the lumped model at c = w, Delta I = 0 (the hexapod: point-mass legs) is the base model
//   (regressor and parameters);
// - noise-free data return theta_b to 1e-9 with exact derivatives, and to the filter's accuracy
//   with filtered ones, for the default prototype and for the lumped one;
// - the physical-consistency checks pass on the truth and fail on a deliberately bad estimate
//   (the single distal link's, and each check on an estimate moved across its bound alone);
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
  bool hexapod() const { return GetParam() == "hexapod"; }
  // The machine with its distal link's centre-of-mass fraction c and centroidal inertia set (the
  // 3-PRC's leg inertia I_l, the Delta's per-bar inertia). The hexapod's legs are two bodies each:
  // the piston rod's centre of mass at c L_min from P_i and the cylinder's at (1 - c) L_min from
  // B_i, the rod's transverse inertia `inertia` and the cylinder's that times m_cyl / m_rod.
  MachinePtr with_link(double c, double inertia) const {
    const MachinePtr m = machine();
    ParameterSet p = m->parameters();
    if (hexapod()) {
      const double L = p["machine.L_min"];
      p.set(m->mass_distribution().parameter, c * L);  // prototype.rod_com
      p.set("prototype.cylinder_com", (1.0 - c) * L);
      p.set("prototype.rod_inertia", inertia);
      p.set("prototype.cylinder_inertia", inertia * p["masses.m_cylinder"] / p["masses.m_rod"]);
      return m->with_parameters(p);
    }
    p.set(m->mass_distribution().parameter, c);
    if (GetParam() == "delta") {
      p.set("prototype.bar_inertia", inertia);
      p.set("prototype.bar_axial_inertia", 0.0);
    } else {
      p.set("prototype.leg_inertia", inertia);
    }
    return m->with_parameters(p);
  }
  // The link's m L^2 (per bar for the Delta's inertia parameter; the hexapod's rod: m_rod L_min^2).
  double link_inertia_scale() const {
    if (hexapod()) {
      const MachinePtr m = machine();  // (its parameters live as long as it does)
      const ParameterSet& p = m->parameters();
      return p["masses.m_rod"] * p["machine.L_min"] * p["machine.L_min"];
    }
    const BaseParameterBounds b = machine()->prototype_base_bounds();
    const double mL2 = b.link_mass * b.link_length * b.link_length;
    return GetParam() == "delta" ? 0.5 * mL2 : mL2;
  }
  // The number of base parameters.
  Eigen::Index base_count() const { return hexapod() ? 7 : 4; }
};

TEST_P(BaseParametersOnMachine, BaseRegressorIsTheKaneModel) {
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const MachinePtr m = with_link(u(rng), (0.02 + 0.3 * u(rng)) * link_inertia_scale());
    testing::MachineStates states(*m, 100 + static_cast<unsigned>(trial));
    const ParamVector th = m->prototype_base_theta();
    ASSERT_EQ(th.size(), base_count());
    ASSERT_EQ(m->prototype_base_names().size(), static_cast<std::size_t>(base_count()));
    for (int k = 0; k < 10; ++k) {
      const testing::MachineState st = states.next();
      const TaskVector a = states.task_vector(5.0);
      RigidBodyDynamics rb;
      m->prototype_dynamics(*st.s, st.xdot, rb);
      const TaskVector f = rb.M * a + rb.h;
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
  ASSERT_EQ(tb.size(), base_count());
  ASSERT_EQ(tl.size(), base_count());
  for (Eigen::Index j = 0; j < tb.size(); ++j) {
    EXPECT_NEAR(tl(j), tb(j), 1e-12 * (std::abs(tb(j)) + 1.0)) << j;
  }
  // What the point masses do not have: Delta I (the hexapod: J_l and the two first moments).
  for (Eigen::Index j = m->theta().size(); j < tl.size(); ++j) EXPECT_NEAR(tl(j), 0.0, 1e-14) << j;
  if (GetParam() != "prc3") {  // the lumped theta is theta_b's first ones at c = w
    for (Eigen::Index j = 0; j < m->theta().size(); ++j)
      EXPECT_NEAR(m->theta()(j), tl(j), 1e-12 * tl(j));
  }
  testing::MachineStates states(*m, 7);
  for (int k = 0; k < 10; ++k) {
    const testing::MachineState st = states.next();
    const TaskVector a = states.task_vector(5.0);
    Regressor Y, Yb;
    m->regressor(*st.s, st.xdot, a, st.xdot, Y);
    m->prototype_regressor(*st.s, st.xdot, a, Yb);
    const TaskVector f = Y * m->theta();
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
// moments, and the link's m L^2 for Delta I (which may be 0). A parameter of no single link that
// is 0 (the hexapod's lumped prototype: J_l and the first moments) has the default prototype's
// value as its scale.
double max_error(const Machine& m, const Eigen::VectorXd& est, const ParamVector& reference) {
  const ParamVector th = m.prototype_base_theta();
  const BaseParameterBounds b = m.prototype_base_bounds();
  double e = 0;
  for (Eigen::Index j = 0; j < th.size(); ++j) {
    const double sc = b.has_link() && j == b.inertia_excess
                          ? b.link_mass * b.link_length * b.link_length
                          : (th(j) != 0.0 ? std::abs(th(j)) : std::abs(reference(j)));
    e = std::max(e, std::abs(est(j) - th(j)) / sc);
  }
  return e;
}

// The filter (window 51, order 4 at 1 kHz, identify.toml's) differentiates the sampled joint
// positions with an error of the order of the motion's fifth derivative times the window's
// fifth moment: along Eq. 21 and D1 the recovered parameters stay within 2e-4 of their scale.
// The hexapod's base regressor along H1 sees its legs' inertia J_l and first moments only
// through small terms, which magnify that bias (9e-4 and 1.2e-3 with 51 samples, the default and
// the lumped prototype): its data take a window of 25 samples (MeasurementOptions' default),
// whose bias is some twenty times smaller (7e-5), to the same 2e-4.
TEST_P(BaseParametersOnMachine, NoiseFreeDataReturnTheBaseParameters) {
  const ParamVector reference = machine()->prototype_base_theta();
  for (const MachinePtr& m : {machine(), machine()->with_lumped_prototype()}) {
    MeasurementOptions o;
    o.exact_derivatives = true;
    const double exact = max_error(*m, base_fit(*m, o), reference);
    EXPECT_LE(exact, 1e-9);
    o.exact_derivatives = false;
    o.sg_half = hexapod() ? 12 : 25;
    o.sg_order = 4;
    const double filtered = max_error(*m, base_fit(*m, o), reference);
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
  const Eigen::Index p = th.size();
  const Eigen::MatrixXd cov = 1e-8 * Eigen::MatrixXd::Identity(p, p);
  const std::vector<ConsistencyCheck> truth = base_consistency(b, names, th, cov);
  EXPECT_EQ(truth.size(), b.positive.size() + (b.has_link() ? 4u : 0u) + b.bounds.size());
  for (const ConsistencyCheck& c : truth) {
    EXPECT_TRUE(c.pass) << c.name;
    EXPECT_GT(c.margin_sd, 0.0) << c.name;
  }
  // The check named `name` on `est` fails, with a negative margin in standard deviations.
  const auto expect_fails = [&](const Eigen::VectorXd& est, const std::string& name) {
    int found = 0;
    for (const ConsistencyCheck& k : base_consistency(b, names, est, cov))
      if (k.name == name) {
        ++found;
        EXPECT_FALSE(k.pass) << name;
        EXPECT_LT(k.margin_sd, 0.0) << name;
      }
    EXPECT_EQ(found, 1) << name;
  };
  // Each mass, inertia or moment made negative.
  for (int k : b.positive) {
    Eigen::VectorXd bad = th;
    bad(k) = -0.1 * std::abs(th(k));
    expect_fails(bad, names[static_cast<std::size_t>(k)] + " > 0");
  }
  // Each further bound: the truth moved along the bound's gradient there to a value of -0.2 times
  // its value at the truth (exactly for a linear bound, beyond it for the hexapod's quadratic one,
  // which is concave along that line).
  for (const BaseParameterBound& g : b.bounds) {
    Eigen::VectorXd slope = g.gradient.head(p);
    double value = slope.dot(th) + g.offset;
    if (g.curvature.size() != 0) {
      value += g.curvature.head(p).dot(th.cwiseAbs2());
      slope += 2.0 * g.curvature.head(p).cwiseProduct(th);
    }
    ASSERT_GT(value, 0.0) << g.name;
    const Eigen::VectorXd bad = th - 1.2 * value / slope.squaredNorm() * slope;
    expect_fails(bad, g.name);
  }
  if (!b.has_link()) return;
  // c from the truth: the prototype's own centre-of-mass fraction (0.5, both 3-DOF machines'
  // defaults).
  const double c = b.fraction_gradient.head(p).dot(th) + b.fraction_offset;
  EXPECT_NEAR(c, m->parameters()[m->mass_distribution().parameter], 1e-12);
  EXPECT_NEAR(c, 0.5, 1e-12);
  // A bad estimate: the link's centre of mass beyond its platform end, a positive Delta I.
  Eigen::VectorXd bad = th;
  bad += (1.0 - c + 0.2) / b.fraction_gradient.squaredNorm() *
         Eigen::VectorXd(b.fraction_gradient.head(p));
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
