// Issue 13, sampled-data sensing: quantised sensing with a resolution of zero equals exact
// sensing, a delay of zero periods equals none, and a delay of n periods shifts the readings by
// exactly n control periods; a resolution r gives readings on the r grid within r / 2 of the
// truth; the backward difference is (q_j - q_{j-1}) / T. First on sampled_readings alone, then in
// the closed loop (solvers/closed_loop.cpp and JointSensor::measure_sampled) with a controller
// whose forces do not depend on what it measures, so that the plant's motion is the same in every
// run and the readings it logs can be compared across runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/effects/sensing.hpp"
#include "solvers/closed_loop.hpp"
#include "tests/effects/effects_fixtures.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

using effects::SampledSensing;

// A smooth joint motion sampled at period T: q_j, q_dot_j.
struct Signal {
  std::vector<Vec3> q, qdot;
};
Signal signal(int n, double T) {
  Signal s;
  for (int j = 0; j < n; ++j) {
    const double t = j * T;
    s.q.emplace_back(0.1 + 0.02 * std::sin(7.0 * t), -0.05 + 0.01 * std::cos(3.0 * t), 0.2 * t * t);
    s.qdot.emplace_back(0.14 * std::cos(7.0 * t), -0.03 * std::sin(3.0 * t), 0.4 * t);
  }
  return s;
}
struct Readings {
  std::vector<Vec3> q, qdot;
};
Readings read_all(const SampledSensing& o, const Signal& s) {
  effects::SensingHistory h;
  Readings r;
  for (std::size_t j = 0; j < s.q.size(); ++j) {
    JointVector q, qd;
    effects::sampled_readings(o, h, s.q[j], s.qdot[j], q, qd);
    r.q.push_back(q);
    r.qdot.push_back(qd);
  }
  return r;
}

TEST(SampledReadings, ZeroResolutionAndDelayAreExact) {
  SampledSensing o;
  o.on = true;
  o.period_s = 1e-3;
  const Signal s = signal(200, o.period_s);
  const Readings r = read_all(o, s);
  for (std::size_t j = 0; j < s.q.size(); ++j) {
    EXPECT_EQ(r.q[j], s.q[j]);
    EXPECT_EQ(r.qdot[j], s.qdot[j]);
  }
}

TEST(SampledReadings, DelayShiftsByWholePeriods) {
  SampledSensing o;
  o.on = true;
  o.period_s = 1e-3;
  const Signal s = signal(200, o.period_s);
  for (double res : {0.0, 1e-5}) {
    for (auto vel : {SampledSensing::Velocity::Exact, SampledSensing::Velocity::Difference}) {
      o.resolution = res;
      o.velocity = vel;
      o.delay_periods = 0;
      const Readings r0 = read_all(o, s);
      for (int n : {1, 3, effects::kMaxDelayPeriods}) {
        SCOPED_TRACE("delay " + std::to_string(n) + ", resolution " + std::to_string(res));
        o.delay_periods = n;
        const Readings rn = read_all(o, s);
        for (std::size_t j = static_cast<std::size_t>(n) + 1; j < s.q.size(); ++j) {
          EXPECT_EQ(rn.q[j], r0.q[j - static_cast<std::size_t>(n)]) << "j = " << j;
          EXPECT_EQ(rn.qdot[j], r0.qdot[j - static_cast<std::size_t>(n)]) << "j = " << j;
        }
        // Before the first instant: the straight line through the first reading at its rate.
        for (int j = 0; j < n; ++j) {
          const Vec3 line = s.q[0] - (n - j) * o.period_s * s.qdot[0];
          const Vec3 expected = res > 0 ? Vec3(res * (line.array() / res).round()) : line;
          EXPECT_LE((rn.q[static_cast<std::size_t>(j)] - expected).cwiseAbs().maxCoeff(), 1e-15);
        }
      }
    }
  }
}

TEST(SampledReadings, QuantisationAndBackwardDifference) {
  SampledSensing o;
  o.on = true;
  o.period_s = 1e-3;
  o.resolution = 1e-5;
  o.velocity = SampledSensing::Velocity::Difference;
  const Signal s = signal(200, o.period_s);
  const Readings r = read_all(o, s);
  for (std::size_t j = 0; j < s.q.size(); ++j) {
    for (int i = 0; i < 3; ++i) {
      const double counts = r.q[j](i) / o.resolution;
      EXPECT_NEAR(counts, std::round(counts), 1e-6);
      EXPECT_LE(std::abs(r.q[j](i) - s.q[j](i)), 0.5 * o.resolution * (1 + 1e-9));
    }
    if (j > 0) {
      const Vec3 d = (r.q[j] - r.q[j - 1]) / o.period_s;
      EXPECT_LE((r.qdot[j] - d).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
  // A ramp of constant rate, unquantised: the difference and the filter give the rate.
  Signal ramp;
  for (int j = 0; j < 50; ++j) {
    ramp.qdot.emplace_back(0.1, -0.2, 0.05);
    ramp.q.push_back(Vec3(0.3, 0.1, -0.2) + (j * o.period_s) * ramp.qdot.back());
  }
  o.resolution = 0;
  for (auto vel : {SampledSensing::Velocity::Difference, SampledSensing::Velocity::Filter}) {
    o.velocity = vel;
    o.filter_hz = 50.0;
    const Readings rr = read_all(o, ramp);
    for (const Vec3& v : rr.qdot) EXPECT_LE((v - ramp.qdot[0]).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// ---- In the closed loop.

class SensingLoop : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    m_ = default_machine(GetParam());
    traj_ = m_->default_trajectory();
    plant_ = std::make_unique<RigidBodyPlant>(m_);
  }
  struct Run {
    SimulationResult result;
    std::vector<testing::LoggedInput> log;
  };
  Run run(const SampledSensing& sensing) {
    Run r;
    testing::FeedforwardLogger c(m_, &r.log);
    SimulationOptions o;
    o.t_end = 0.2;
    o.mode = ControlMode::Sampled;
    o.control_rate_hz = 1000.0;
    o.sensor.sampled = sensing;
    ClosedLoopSimulator sim;
    r.result = sim.run(*plant_, c, *traj_, o);
    EXPECT_TRUE(r.result.ok) << r.result.failure_message;
    return r;
  }
  MachinePtr m_;
  std::unique_ptr<Trajectory> traj_;
  std::unique_ptr<Plant> plant_;
};

// Every value of v and w (of one size), bit for bit.
template <class V>
bool same_bits(const V& v, const V& w) {
  return v.size() == w.size() &&
         std::memcmp(v.data(), w.data(), static_cast<std::size_t>(v.size()) * sizeof(double)) == 0;
}

void expect_same_motion(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_TRUE(same_bits(a.samples[k].x, b.samples[k].x)) << "k = " << k;
    ASSERT_TRUE(same_bits(a.samples[k].f, b.samples[k].f)) << "k = " << k;
  }
}

TEST_P(SensingLoop, ZeroResolutionAndDelayEqualExactSensingBitForBit) {
  const Run exact = run(SampledSensing{});  // the sampled path off: measure_joints
  SampledSensing zero;
  zero.on = true;  // resolution 0, delay 0, exact velocity
  const Run sampled = run(zero);
  ASSERT_EQ(exact.log.size(), 201u);  // one control update per period, t = 0 included
  ASSERT_EQ(sampled.log.size(), exact.log.size());
  for (std::size_t j = 0; j < exact.log.size(); ++j) {
    EXPECT_EQ(sampled.log[j].t, exact.log[j].t);
    EXPECT_TRUE(same_bits(sampled.log[j].x, exact.log[j].x)) << "j = " << j;
    EXPECT_TRUE(same_bits(sampled.log[j].xdot, exact.log[j].xdot)) << "j = " << j;
  }
  expect_same_motion(exact.result, sampled.result);
}

TEST_P(SensingLoop, DelayShiftsTheReadingsByWholeControlPeriods) {
  const Run exact = run(SampledSensing{});
  const double T = 1e-3;
  const TaskSpace& space = m_->task_space();
  for (int n : {1, 3}) {
    SCOPED_TRACE("delay " + std::to_string(n));
    SampledSensing d;
    d.on = true;
    d.delay_periods = n;
    const Run delayed = run(d);
    expect_same_motion(exact.result, delayed.result);  // the forces ignore the measurement
    ASSERT_EQ(delayed.log.size(), exact.log.size());
    const std::size_t N = static_cast<std::size_t>(n);
    double worst = 0;
    for (std::size_t j = N; j < exact.log.size(); ++j) {
      EXPECT_DOUBLE_EQ(delayed.log[j].t, exact.log[j - N].t + n * T);
      // The poses' difference on the task space (m; with orientation also rad).
      worst = std::max(
          worst, space.difference(delayed.log[j].x, exact.log[j - N].x).cwiseAbs().maxCoeff());
      worst = std::max(worst, (delayed.log[j].xdot - exact.log[j - N].xdot).cwiseAbs().maxCoeff());
    }
    // FK's tolerance (its start differs: the true position now, not then).
    EXPECT_LT(worst, 1e-11);
    // The first n instants: the line through the first reading, q_0 - (n - j) T q_dot_0.
    auto s0 = m_->create_state();
    m_->kinematics(exact.log[0].x, *s0);
    const JointVector qdot0 = s0->J * exact.log[0].xdot;
    for (std::size_t j = 0; j < N; ++j) {
      const JointVector q = m_->inverse_kinematics(delayed.log[j].x);
      const JointVector line = s0->q - (static_cast<double>(N - j) * T) * qdot0;
      EXPECT_LT((q - line).cwiseAbs().maxCoeff(), 1e-11);
    }
  }
}

TEST_P(SensingLoop, QuantisedReadingsLieOnTheEncoderGrid) {
  const Run exact = run(SampledSensing{});
  SampledSensing qs;
  qs.on = true;
  qs.resolution = m_->joints()[0].unit == "rad" ? 1e-5 : 1e-6;  // per count
  qs.velocity = SampledSensing::Velocity::Difference;
  const Run quant = run(qs);
  expect_same_motion(exact.result, quant.result);
  ASSERT_EQ(quant.log.size(), exact.log.size());
  const double T = 1e-3;
  const int nq = m_->nq();
  JointVector q_prev = JointVector::Zero(nq);
  for (std::size_t j = 0; j < quant.log.size(); ++j) {
    const JointVector q = m_->inverse_kinematics(quant.log[j].x);
    const JointVector q_true = m_->inverse_kinematics(exact.log[j].x);
    ASSERT_EQ(q.size(), nq);
    for (int i = 0; i < nq; ++i) {
      const double counts = q(i) / qs.resolution;
      EXPECT_NEAR(counts, std::round(counts), 1e-5) << "j = " << j;
      EXPECT_LE(std::abs(q(i) - q_true(i)), 0.5 * qs.resolution * (1 + 1e-6));
    }
    if (j > 0) {
      // The measured velocity maps back to the backward difference of the counts.
      auto s = m_->create_state();
      m_->kinematics(quant.log[j].x, *s);
      const JointVector diff = (JointVector(qs.resolution * (q.array() / qs.resolution).round()) -
                                JointVector(qs.resolution * (q_prev.array() / qs.resolution).round())) /
                               T;
      EXPECT_LE((s->J * quant.log[j].xdot - diff).cwiseAbs().maxCoeff(), 1e-8 * (1 + diff.norm()));
    }
    q_prev = q;
  }
}

TEST_P(SensingLoop, RefusedInContinuousMode) {
  std::vector<testing::LoggedInput> log;
  testing::FeedforwardLogger c(m_, &log);
  SimulationOptions o;
  o.t_end = 0.01;
  o.sensor.sampled.on = true;
  ClosedLoopSimulator sim;
  EXPECT_THROW(sim.run(*plant_, c, *traj_, o), Error);
}

INSTANTIATE_TEST_SUITE_P(Machines, SensingLoop, ::testing::ValuesIn(testing::machine_names()),
                         testing::MachineParamName());

}  // namespace
}  // namespace pkmlab
