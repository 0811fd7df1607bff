// Issue 13, the two-mass structural mode: with the joint locked, each axis's motor-side mass
// vibrates at the configured frequency f = sqrt(k / m_m) / (2 pi) and damping ratio
// zeta = c / (2 sqrt(k m_m)), to 0.1 %. Two independent readings of EffectsPlant::dynamics:
// (a) the eigenvalues of the 2 x 2 linear system of each axis (of the nq axes), from central differences of the
// motor-side rates (and no coupling between axes or into the joint); (b) the free vibration
// integrated by CVODE, its damped period from the zero crossings and its logarithmic decrement
// over whole periods.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"
#include "tests/support/numdiff.hpp"

namespace pkmlab {
namespace {

struct ModeCase {
  double frequency_hz, damping_ratio;
};

class StructuralMode : public ::testing::TestWithParam<std::tuple<std::string, ModeCase>> {
 public:
  void SetUp() override {
    m_ = default_machine(std::get<0>(GetParam()));
    const ModeCase mc = std::get<1>(GetParam());
    e_.mode.frequency_hz = mc.frequency_hz;
    e_.mode.damping_ratio = mc.damping_ratio;
    // A motor-side mass of the joint's kind: 2 kg on a slide, 0.05 kg m^2 on a turn.
    e_.mode.motor_mass = m_->joints()[0].unit == "rad" ? 0.05 : 2.0;
    p_ = testing::effects_plant(m_, e_);
    s_ = m_->create_state();
    m_->kinematics(m_->home(), *s_);
    nq_ = m_->nq();
    rest_ = TaskVector::Zero(m_->nv());
    f_ = m_->prototype_inverse_dynamics(*s_, rest_, rest_);
  }
  // The motor-side rates (2 nq: positions' rates, then velocities') at the locked joint (home,
  // x_dot = 0) for motor states y (2 nq).
  void mode_rates(const double* y, double* out) const {
    std::vector<double> z(static_cast<std::size_t>(p_->state_size()), 0.0), zd(z.size(), 0.0);
    const int at = p_->layout().mode;
    for (int k = 0; k < 2 * nq_; ++k) z[static_cast<std::size_t>(at + k)] = y[k];
    p_->dynamics(0.0, *s_, rest_, f_, z.data(), zd.data());
    for (int k = 0; k < 2 * nq_; ++k) out[k] = zd[static_cast<std::size_t>(at + k)];
  }
  MachinePtr m_;
  effects::PlantEffects e_;
  std::unique_ptr<effects::EffectsPlant> p_;
  std::unique_ptr<KinematicState> s_;
  int nq_ = 0;
  TaskVector rest_;
  JointVector f_;
};

TEST_P(StructuralMode, EigenvaluesHaveTheConfiguredFrequencyAndDamping) {
  const ModeCase mc = std::get<1>(GetParam());
  ASSERT_GE(p_->layout().mode, 0);
  // Around the static equilibrium (written out here: q + f / k with k = m_m (2 pi f)^2).
  const double k_spring = e_.mode.motor_mass * std::pow(2.0 * kPi * mc.frequency_hz, 2);
  const int n = nq_, n2 = 2 * nq_;
  std::vector<double> y0(static_cast<std::size_t>(n2));
  for (int i = 0; i < n; ++i) {
    y0[static_cast<std::size_t>(i)] = s_->q(i) + f_(i) / k_spring;
    y0[static_cast<std::size_t>(n + i)] = 0.0;
  }
  std::vector<double> r0(y0.size());
  mode_rates(y0.data(), r0.data());
  for (int k = 0; k < n2; ++k)
    EXPECT_NEAR(r0[static_cast<std::size_t>(k)], 0.0, 1e-9) << "not at rest at equilibrium";
  // The 2 nq x 2 nq Jacobian by central differences (the system is linear: exact to round-off).
  Eigen::MatrixXd A(n2, n2);
  const double h[2] = {1e-6, 1e-4};  // position (m or rad), velocity
  for (int j = 0; j < n2; ++j) {
    std::vector<double> yp = y0, ym = y0, rp(y0.size()), rm(y0.size());
    const double d = h[j < n ? 0 : 1];
    yp[static_cast<std::size_t>(j)] += d;
    ym[static_cast<std::size_t>(j)] -= d;
    mode_rates(yp.data(), rp.data());
    mode_rates(ym.data(), rm.data());
    for (int k = 0; k < n2; ++k)
      A(k, j) = (rp[static_cast<std::size_t>(k)] - rm[static_cast<std::size_t>(k)]) / (2.0 * d);
  }
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    // The axis's 2 x 2 block [[0, 1], [-w^2, -2 zeta w]]; nothing from the other axes.
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      for (int r : {i, n + i}) {
        for (int c : {j, n + j}) {
          EXPECT_NEAR(A(r, c), 0.0, 1e-6 * std::abs(A(n + i, i)));
        }
      }
    }
    Eigen::Matrix2d B;
    B << A(i, i), A(i, n + i), A(n + i, i), A(n + i, n + i);
    const Eigen::Vector2cd ev = B.eigenvalues();
    // lambda = -zeta w +- i w sqrt(1 - zeta^2): |lambda| = w, -Re / |lambda| = zeta.
    const double w = std::abs(ev(0));
    const double zeta = -ev(0).real() / w;
    EXPECT_NEAR(std::abs(ev(1)), w, 1e-9 * w);
    EXPECT_NEAR(w / (2.0 * kPi), mc.frequency_hz, 1e-3 * mc.frequency_hz);
    EXPECT_NEAR(zeta, mc.damping_ratio, 1e-3 * mc.damping_ratio);
    RecordProperty("rel_freq_error_axis" + std::to_string(i),
                   testing::sci(w / (2.0 * kPi) / mc.frequency_hz - 1.0));
  }
}

// The free vibration: motor states as deviations u from the equilibrium (amplitudes differ per
// axis), integrated with the joint locked.
struct FreeVibration {
  const StructuralMode* test;
  std::vector<double> eq;  // 2 nq
  static void rhs(void* ctx, double, const double* u, double* udot) {
    auto& F = *static_cast<FreeVibration*>(ctx);
    double y[2 * kMaxDof];
    for (std::size_t k = 0; k < F.eq.size(); ++k) y[k] = F.eq[k] + u[k];
    F.test->mode_rates(y, udot);
  }
};

TEST_P(StructuralMode, FreeVibrationHasTheConfiguredPeriodAndDecrement) {
  const ModeCase mc = std::get<1>(GetParam());
  const double w_n = 2.0 * kPi * mc.frequency_hz;
  const double T_d = 2.0 * kPi / (w_n * std::sqrt(1.0 - mc.damping_ratio * mc.damping_ratio));
  const int n = nq_, n2 = 2 * nq_;
  FreeVibration fv{this, std::vector<double>(static_cast<std::size_t>(n2), 0.0)};
  const double k_spring = e_.mode.motor_mass * w_n * w_n;
  for (int i = 0; i < n; ++i) fv.eq[static_cast<std::size_t>(i)] = s_->q(i) + f_(i) / k_spring;
  const double amp = 1e-4;  // m or rad
  // Each axis its own amplitude (the first three those of a 3-DOF machine), at rest.
  const double amplitude[kMaxDof] = {1.0, -0.5, 0.25, -0.8, 0.6, -0.35};
  std::vector<double> u0(static_cast<std::size_t>(n2), 0.0);
  for (int i = 0; i < n; ++i) u0[static_cast<std::size_t>(i)] = amplitude[i] * amp;
  IntegratorOptions opt;
  opt.method = OdeMethod::Adams;
  opt.rtol = 1e-12;
  opt.atol = 1e-20;
  opt.max_step = T_d / 50.0;
  CvodeIntegrator cv(n2, &FreeVibration::rhs, &fv, opt);
  // Pass 1: a fine grid over 6 expected periods; zero crossings by linear interpolation.
  const int per = 4000, n_periods = 6;
  const double dt = T_d / per;
  cv.reset(0.0, u0.data());
  std::vector<std::vector<double>> crossings(static_cast<std::size_t>(n));
  std::vector<double> u(u0.size()), prev = u0;
  for (int step = 1; step <= per * n_periods; ++step) {
    const double t = step * dt;
    cv.advance(t, u.data());
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
      if ((prev[i] > 0) != (u[i] > 0))
        crossings[i].push_back(t - dt * u[i] / (u[i] - prev[i]));
    prev = u;
  }
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    const auto& c = crossings[static_cast<std::size_t>(i)];
    ASSERT_GE(c.size(), 10u);
    // Zero crossings of a damped sinusoid lie exactly half a damped period apart.
    const double Td_meas = 2.0 * (c.back() - c.front()) / static_cast<double>(c.size() - 1);
    // Pass 2: the decrement over whole measured periods, u(t0 + n T_d) / u(t0), at t0 a quarter
    // period after the first crossing (near a peak).
    const double t0 = c.front() + 0.25 * Td_meas;
    const int periods = 4;
    cv.reset(0.0, u0.data());
    std::vector<double> ua(u0.size()), ub(u0.size());
    cv.advance(t0, ua.data());
    cv.advance(t0 + periods * Td_meas, ub.data());
    const std::size_t a = static_cast<std::size_t>(i);
    const double delta = std::log(ua[a] / ub[a]) / periods;  // per period
    const double zeta = delta / std::sqrt(4.0 * kPi * kPi + delta * delta);
    const double f_meas = 1.0 / (Td_meas * std::sqrt(1.0 - zeta * zeta));
    EXPECT_NEAR(f_meas, mc.frequency_hz, 1e-3 * mc.frequency_hz);
    EXPECT_NEAR(zeta, mc.damping_ratio, 1e-3 * mc.damping_ratio);
    RecordProperty("rel_freq_error_axis" + std::to_string(i),
                   testing::sci(f_meas / mc.frequency_hz - 1.0));
    RecordProperty("rel_zeta_error_axis" + std::to_string(i),
                   testing::sci(zeta / mc.damping_ratio - 1.0));
  }
}

// The encoder on the motor side reads the motor states; on the joint side, the joint.
TEST_P(StructuralMode, EncoderSide) {
  std::vector<double> z(static_cast<std::size_t>(p_->state_size()), 0.0);
  const int at = p_->layout().mode;
  for (int k = 0; k < 2 * nq_; ++k) z[static_cast<std::size_t>(at + k)] = 0.1 * (k + 1);
  // A velocity (with orientation: also a turn, rad/s).
  const double v[kMaxDof] = {0.05, -0.02, 0.03, 0.1, -0.05, 0.08};
  TaskVector xdot(m_->nv());
  for (int k = 0; k < m_->nv(); ++k) xdot(k) = v[k];
  JointVector q, qdot;
  p_->joint_readings(*s_, xdot, z.data(), q, qdot);
  EXPECT_EQ(q, s_->q);
  // The plain plant's q_dot = J x_dot, as mul() computes it.
  EXPECT_LE((qdot - mul(s_->J, xdot)).cwiseAbs().maxCoeff(), 0.0);
  effects::PlantEffects e = e_;
  e.mode.encoder_on_motor = true;
  auto pm = testing::effects_plant(m_, e);
  pm->joint_readings(*s_, xdot, z.data(), q, qdot);
  ASSERT_EQ(q.size(), nq_);
  ASSERT_EQ(qdot.size(), nq_);
  for (int i = 0; i < nq_; ++i) {
    EXPECT_EQ(q(i), z[static_cast<std::size_t>(at + i)]);
    EXPECT_EQ(qdot(i), z[static_cast<std::size_t>(at + nq_ + i)]);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Machines, StructuralMode,
    ::testing::Combine(::testing::ValuesIn(testing::machine_names()),
                       ::testing::Values(ModeCase{6.0, 0.05}, ModeCase{6.0, 0.2},
                                         ModeCase{40.0, 0.02})),
    [](const ::testing::TestParamInfo<std::tuple<std::string, ModeCase>>& i) {
      const ModeCase& c = std::get<1>(i.param);
      return std::get<0>(i.param) + "_f" + std::to_string(static_cast<int>(c.frequency_hz)) +
             "_zeta" + std::to_string(static_cast<int>(std::lround(c.damping_ratio * 100)));
    });

}  // namespace
}  // namespace pkmlab
