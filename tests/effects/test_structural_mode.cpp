// Issue 13, the two-mass structural mode: with the joint locked, each axis's motor-side mass
// vibrates at the configured frequency f = sqrt(k / m_m) / (2 pi) and damping ratio
// zeta = c / (2 sqrt(k m_m)), to 0.1 %. Two independent readings of EffectsPlant::dynamics:
// (a) the eigenvalues of the 2 x 2 linear system of each axis, from central differences of the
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
    f_ = m_->prototype_inverse_dynamics(*s_, Vec3::Zero(), Vec3::Zero());
  }
  // The motor-side rates (6) at the locked joint (home, x_dot = 0) for motor states y (6).
  void mode_rates(const double* y, double* out) const {
    std::vector<double> z(static_cast<std::size_t>(p_->state_size()), 0.0), zd(z.size(), 0.0);
    const int at = p_->layout().mode;
    for (int k = 0; k < 6; ++k) z[static_cast<std::size_t>(at + k)] = y[k];
    p_->dynamics(0.0, *s_, Vec3::Zero(), f_, z.data(), zd.data());
    for (int k = 0; k < 6; ++k) out[k] = zd[static_cast<std::size_t>(at + k)];
  }
  MachinePtr m_;
  effects::PlantEffects e_;
  std::unique_ptr<effects::EffectsPlant> p_;
  std::unique_ptr<KinematicState> s_;
  Vec3 f_;
};

TEST_P(StructuralMode, EigenvaluesHaveTheConfiguredFrequencyAndDamping) {
  const ModeCase mc = std::get<1>(GetParam());
  ASSERT_GE(p_->layout().mode, 0);
  // Around the static equilibrium (written out here: q + f / k with k = m_m (2 pi f)^2).
  const double k_spring = e_.mode.motor_mass * std::pow(2.0 * kPi * mc.frequency_hz, 2);
  double y0[6];
  for (int i = 0; i < 3; ++i) {
    y0[i] = s_->q(i) + f_(i) / k_spring;
    y0[3 + i] = 0.0;
  }
  double r0[6];
  mode_rates(y0, r0);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(r0[k], 0.0, 1e-9) << "not at rest at equilibrium";
  // The 6 x 6 Jacobian by central differences (the system is linear: exact to round-off).
  Eigen::Matrix<double, 6, 6> A;
  const double h[2] = {1e-6, 1e-4};  // position (m or rad), velocity
  for (int j = 0; j < 6; ++j) {
    double yp[6], ym[6], rp[6], rm[6];
    for (int k = 0; k < 6; ++k) yp[k] = ym[k] = y0[k];
    const double d = h[j < 3 ? 0 : 1];
    yp[j] += d;
    ym[j] -= d;
    mode_rates(yp, rp);
    mode_rates(ym, rm);
    for (int k = 0; k < 6; ++k) A(k, j) = (rp[k] - rm[k]) / (2.0 * d);
  }
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    // The axis's 2 x 2 block [[0, 1], [-w^2, -2 zeta w]]; nothing from the other axes.
    for (int j = 0; j < 3; ++j) {
      if (j == i) continue;
      for (int r : {i, 3 + i}) {
        for (int c : {j, 3 + j}) {
          EXPECT_NEAR(A(r, c), 0.0, 1e-6 * std::abs(A(3 + i, i)));
        }
      }
    }
    Eigen::Matrix2d B;
    B << A(i, i), A(i, 3 + i), A(3 + i, i), A(3 + i, 3 + i);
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
  double eq[6];
  static void rhs(void* ctx, double, const double* u, double* udot) {
    auto& F = *static_cast<FreeVibration*>(ctx);
    double y[6];
    for (int k = 0; k < 6; ++k) y[k] = F.eq[k] + u[k];
    F.test->mode_rates(y, udot);
  }
};

TEST_P(StructuralMode, FreeVibrationHasTheConfiguredPeriodAndDecrement) {
  const ModeCase mc = std::get<1>(GetParam());
  const double w_n = 2.0 * kPi * mc.frequency_hz;
  const double T_d = 2.0 * kPi / (w_n * std::sqrt(1.0 - mc.damping_ratio * mc.damping_ratio));
  FreeVibration fv{this, {}};
  const double k_spring = e_.mode.motor_mass * w_n * w_n;
  for (int i = 0; i < 3; ++i) {
    fv.eq[i] = s_->q(i) + f_(i) / k_spring;
    fv.eq[3 + i] = 0.0;
  }
  const double amp = 1e-4;  // m or rad
  double u0[6] = {amp, -0.5 * amp, 0.25 * amp, 0, 0, 0};
  IntegratorOptions opt;
  opt.method = OdeMethod::Adams;
  opt.rtol = 1e-12;
  opt.atol = 1e-20;
  opt.max_step = T_d / 50.0;
  CvodeIntegrator cv(6, &FreeVibration::rhs, &fv, opt);
  // Pass 1: a fine grid over 6 expected periods; zero crossings by linear interpolation.
  const int per = 4000, n_periods = 6;
  const double dt = T_d / per;
  cv.reset(0.0, u0);
  std::vector<std::vector<double>> crossings(3);
  double u[6], prev[6];
  for (int k = 0; k < 6; ++k) prev[k] = u0[k];
  for (int n = 1; n <= per * n_periods; ++n) {
    const double t = n * dt;
    cv.advance(t, u);
    for (int i = 0; i < 3; ++i)
      if ((prev[i] > 0) != (u[i] > 0))
        crossings[static_cast<std::size_t>(i)].push_back(t - dt * u[i] / (u[i] - prev[i]));
    for (int k = 0; k < 6; ++k) prev[k] = u[k];
  }
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    const auto& c = crossings[static_cast<std::size_t>(i)];
    ASSERT_GE(c.size(), 10u);
    // Zero crossings of a damped sinusoid lie exactly half a damped period apart.
    const double Td_meas = 2.0 * (c.back() - c.front()) / static_cast<double>(c.size() - 1);
    // Pass 2: the decrement over whole measured periods, u(t0 + n T_d) / u(t0), at t0 a quarter
    // period after the first crossing (near a peak).
    const double t0 = c.front() + 0.25 * Td_meas;
    const int n = 4;
    cv.reset(0.0, u0);
    double ua[6], ub[6];
    cv.advance(t0, ua);
    cv.advance(t0 + n * Td_meas, ub);
    const double delta = std::log(ua[i] / ub[i]) / n;  // per period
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
  for (int k = 0; k < 6; ++k) z[static_cast<std::size_t>(at + k)] = 0.1 * (k + 1);
  const Vec3 xdot(0.05, -0.02, 0.03);
  JointVector q, qdot;
  p_->joint_readings(*s_, xdot, z.data(), q, qdot);
  EXPECT_EQ(q, s_->q);
  EXPECT_LE((qdot - Mat3(s_->J) * xdot).cwiseAbs().maxCoeff(), 0.0);
  effects::PlantEffects e = e_;
  e.mode.encoder_on_motor = true;
  auto pm = testing::effects_plant(m_, e);
  pm->joint_readings(*s_, xdot, z.data(), q, qdot);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(q(i), z[static_cast<std::size_t>(at + i)]);
    EXPECT_EQ(qdot(i), z[static_cast<std::size_t>(at + 3 + i)]);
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
